# OMPL has no imported target in Debian 12; its first library entry (libompl.so) carries the
# boost runtimes it needs.
find_package(ompl REQUIRED)
list(GET OMPL_LIBRARIES 0 DENSEREWARD_OMPL_LIBRARY)
densereward_add_plugin(ompl SOURCES ompl_planner.cpp LINK ${DENSEREWARD_OMPL_LIBRARY})
target_include_directories(densereward_ompl SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
