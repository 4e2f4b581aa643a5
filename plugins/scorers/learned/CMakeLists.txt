# The learned visual reward model (scorer and trainer). libtorch's headers stay inside this plugin:
# nothing else in the build includes them. Built when Debian's libtorch-dev is installed (see
# the top-level option DENSEREWARD_LEARNED).
densereward_add_plugin(learned SOURCES learned_plugin.cpp learned_trainer.cpp reward_net.cpp
  LINK densereward_reward_inputs ${TORCH_LIBRARIES} onnx ALIASES learned_trainer)
target_compile_options(densereward_learned PRIVATE ${TORCH_CXX_FLAGS})
# libtorch's headers warn under -Wextra; they come in as system headers.
get_target_property(_torch_includes torch INTERFACE_INCLUDE_DIRECTORIES)
if(_torch_includes)
  target_include_directories(densereward_learned SYSTEM PRIVATE ${_torch_includes})
endif()
