find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
densereward_add_plugin(openai_vlm SOURCES openai_vlm_scorer.cpp
  LINK PkgConfig::HTTPLIB nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
# The last place the shipped prompt is looked for: the source tree this plugin was built from (an
# installed plugin finds share/densereward/configs beside it first).
target_compile_definitions(densereward_openai_vlm PRIVATE DENSEREWARD_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
