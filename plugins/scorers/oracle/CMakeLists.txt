densereward_add_plugin(oracle SOURCES oracle_scorer.cpp)
