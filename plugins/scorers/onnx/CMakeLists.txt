# The ONNX scorer: OpenCV's DNN module runs the graph; ONNX's protobuf classes (Debian's
# libonnx-dev) read its input shapes and metadata. Built when libonnx-dev is installed.
find_package(OpenCV REQUIRED COMPONENTS core dnn)
densereward_add_plugin(onnx SOURCES onnx_scorer.cpp LINK densereward_reward_inputs opencv_core opencv_dnn onnx_proto)
