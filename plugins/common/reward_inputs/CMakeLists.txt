# The input contract of the image reward models (the libtorch `learned` scorer and the OpenCV DNN
# `onnx` scorer): frame stacks, instruction features and the metadata both model formats carry.
# Plugin-side code: depends on the SDK and OpenCV only.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(densereward_reward_inputs STATIC reward_inputs.cpp)
target_include_directories(densereward_reward_inputs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(densereward_reward_inputs PUBLIC DenseReward::sdk PRIVATE opencv_core opencv_imgproc)
set_target_properties(densereward_reward_inputs PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
densereward_project_warnings(densereward_reward_inputs)
