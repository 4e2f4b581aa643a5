# The core: plugin loader, config, episodes, generation, datasets, evaluation, training, MPC, the
# workflows over them; and the CLI front over the workflows.
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)
find_package(mujoco REQUIRED)  # MJCF robots and demonstrations' models are read by MuJoCo's own compiler
find_package(tinyxml2 REQUIRED)  # demonstrations' MJCF turned into MuJoCo 2.2's (demos/)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(fcl REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # plugin libraries' digests (core/common/files.h)

add_library(densereward_core SHARED
  common/files.cpp
  common/statistics.cpp
  common/image_file.cpp
  plugin_loader/plugin_registry.cpp
  config/param_values.cpp
  config/pipeline_config.cpp
  robot/mesh_loader.cpp
  robot/robot_loader.cpp
  robot/mjcf_robot.cpp
  demos/robosuite_demos.cpp
  demos/demo_labeller.cpp
  demos/demo_branch.cpp
  kinematics/robot_kinematics.cpp
  scene/body_extent.cpp
  scene/image_region.cpp
  scene/appearance.cpp
  scene/object_library.cpp
  scene/scene_sampler.cpp
  scene/world_factory.cpp
  planning/collision_scene.cpp
  episode/episode_options.cpp
  episode/contact_probe.cpp
  episode/arm_session.cpp
  episode/episode_tracker.cpp
  episode/plausibility.cpp
  episode/episode_runner.cpp
  pipeline/generator.cpp
  pipeline/generation_stats.cpp
  pipeline/slot_plan.cpp
  pipeline/plugin_set.cpp
  pipeline/attempt_source.cpp
  pipeline/fault_policy.cpp
  pipeline/committer.cpp
  pipeline/source_comparison.cpp
  pipeline/worker_process.cpp
  pipeline/run_directory.cpp
  pipeline/merge.cpp
  dataset/hdf5_writer.cpp
  dataset/ee_actions.cpp
  dataset/hdf5_attrs.cpp
  dataset/candidate_groups.cpp
  dataset/hdf5_shards.cpp
  dataset/episode_checksum.cpp
  dataset/dataset_verify.cpp
  dataset/previews.cpp
  dataset/hdf5_reader.cpp
  dataset/hdf5_safe_read.cpp
  dataset/swift_export.cpp
  dataset/episode_split.cpp
  dataset/scene_overlap.cpp
  evaluation/evaluator.cpp
  evaluation/knn_reference.cpp
  evaluation/occlusion.cpp
  training/training_data.cpp
  training/ablation_options.cpp
  workflows/ablation.cpp
  workflows/context.cpp
  workflows/generate.cpp
  workflows/train.cpp
  workflows/evaluate.cpp
  workflows/export.cpp
  workflows/ablate.cpp
  rl/reward_shaping.cpp
  rl/rl_env_options.cpp
  rl/rl_env.cpp
  workflows/rl.cpp
  workflows/check.cpp
  workflows/scene.cpp
  workflows/shape.cpp
  workflows/label.cpp
  workflows/mpc.cpp
  workflows/explain.cpp
  workflows/bench.cpp
  service/reward_service.cpp
  mpc/mpc_options.cpp
  mpc/mpc_runner.cpp
  report/html_report.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)

# The report's CSS and JS are files in the tree, embedded into the library at build time.
set(REPORT_ASSETS "kCss=${CMAKE_CURRENT_SOURCE_DIR}/report/assets/report.css|kJs=${CMAKE_CURRENT_SOURCE_DIR}/report/assets/report.js")
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp "-DASSETS=${REPORT_ASSETS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/report/embed_assets.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/assets/report.css ${CMAKE_CURRENT_SOURCE_DIR}/report/assets/report.js
    ${CMAKE_CURRENT_SOURCE_DIR}/report/embed_assets.cmake
  COMMENT "Embedding the report's CSS and JS" VERBATIM)
target_include_directories(densereward_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(densereward_core PUBLIC DenseReward::sdk yaml-cpp ${CMAKE_DL_LIBS}
  PRIVATE urdfdom::urdfdom_model assimp::assimp mujoco::mujoco tinyxml2::tinyxml2 fcl opencv_core opencv_imgproc opencv_imgcodecs
  opencv_videoio nlohmann_json::nlohmann_json PkgConfig::HTTPLIB ZLIB::ZLIB OpenSSL::Crypto)
target_include_directories(densereward_core SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(densereward_core PUBLIC ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_compile_definitions(densereward_core PRIVATE DENSEREWARD_PLUGIN_SUBDIR="${DENSEREWARD_PLUGIN_SUBDIR}"
  DENSEREWARD_VERSION="${PROJECT_VERSION}")  # the project's one version, written into every dataset
# The install prefix's plugin folder, a last place to look, reaches one file only, outside the unity
# batches. A wheel has none: its prefix is a temporary folder that pip moves, so the core finds the
# plugins beside itself.
set(DENSEREWARD_PREFIX_PLUGIN_DIR "${CMAKE_INSTALL_PREFIX}/${DENSEREWARD_PLUGIN_SUBDIR}")
if(SKBUILD)
  set(DENSEREWARD_PREFIX_PLUGIN_DIR "")
endif()
set_source_files_properties(plugin_loader/plugin_registry.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
  COMPILE_DEFINITIONS DENSEREWARD_INSTALL_PLUGIN_DIR="${DENSEREWARD_PREFIX_PLUGIN_DIR}")
densereward_project_warnings(densereward_core)
# Where shipped_file() finds the source tree's configs when nothing is installed; one file only, so
# that the absolute path keeps ccache's other entries valid in any clone.
set_source_files_properties(common/files.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
  COMPILE_DEFINITIONS DENSEREWARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The commands (a static library, so that their unit tests link them), and the program that parses
# the arguments (CLI11 stays in main.cpp: it is slow to compile).
add_library(densereward_cli STATIC
  cli/interrupt.cpp
  cli/plugin_commands.cpp
  cli/config_commands.cpp
  cli/scene_commands.cpp
  cli/generate_commands.cpp
  cli/eval_commands.cpp
  cli/serve_command.cpp
  cli/mpc_command.cpp
  cli/explain_command.cpp
  cli/report_command.cpp
  cli/bench_command.cpp
  cli/train_commands.cpp
  cli/ablate_command.cpp)
target_link_libraries(densereward_cli PUBLIC densereward_core)
densereward_project_warnings(densereward_cli)
add_executable(densereward cli/main.cpp)
target_link_libraries(densereward PRIVATE densereward_cli CLI11::CLI11)
target_compile_definitions(densereward PRIVATE DENSEREWARD_VERSION="${PROJECT_VERSION}")
set_target_properties(densereward PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
densereward_project_warnings(densereward)

install(TARGETS densereward_core densereward
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/densereward/configs)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/lerobot_export.py DESTINATION ${CMAKE_INSTALL_DATADIR}/densereward/tools)

# The Python bindings, when pybind11 (Debian's pybind11-dev) and Python's headers are installed.
option(DENSEREWARD_WITH_PYTHON "build the Python bindings (the densereward package) when pybind11 is installed" ON)
if(DENSEREWARD_WITH_PYTHON)
  add_subdirectory(python)
endif()
