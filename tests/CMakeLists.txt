# GoogleTest suites run by ctest. Labels: loader, config, plugins, cli, sdk, report, ... (CI runs the loader
# and config labels again under ASan+UBSan).
find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(fixtures/plugins)
add_subdirectory(fuzz)

set(TEST_DEFINITIONS
  DR_PLUGIN_DIR="${DENSEREWARD_PLUGIN_OUTPUT_DIR}"
  DR_FIXTURE_BROKEN_DIR="${FIXTURE_BROKEN_DIR}"
  DR_FIXTURE_DUP_DIR="${FIXTURE_DUP_DIR}"
  DR_FIXTURE_SCORER_DIR="${FIXTURE_SCORER_DIR}"
  DR_FIXTURE_FAULTS_DIR="${FIXTURE_FAULTS_DIR}"
  DR_FIXTURE_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures/configs"
  DR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DR_CLI="$<TARGET_FILE:densereward>")

function(densereward_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE densereward_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ${TEST_DEFINITIONS})
  densereward_project_warnings(${name})
  add_dependencies(${name} ${FIXTURE_TARGETS} densereward densereward_monotonic
    densereward_mountain densereward_success densereward_baselines densereward_mujoco
    densereward_mujoco_gl densereward_ompl densereward_antipodal densereward_scaled densereward_dip_recover
    densereward_collision densereward_miss densereward_fall densereward_smooth densereward_recover
    densereward_oracle densereward_openai_vlm densereward_bullet densereward_simbody densereward_explore densereward_follow)
  # ${name}_COST: ctest starts tests of a higher COST first (a fresh clone has no timings yet).
  set(cost)
  if(DEFINED ${name}_COST)
    set(cost COST ${${name}_COST})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} ${cost} DISCOVERY_MODE PRE_TEST)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # "unit/support/...", "integration/support/..."
endfunction()

# Unit tests mirror the source tree (tests/unit/core/M/F_test.cpp tests core/M/F.{h,cpp},
# tests/unit/plugins/K/P/F_test.cpp plugins/K/P/F.*, tests/unit/sdk/H_test.cpp
# sdk/include/densereward/H.h; tests/layout_test.py checks it); integration tests are grouped by feature
# in tests/integration/. One executable per area keeps the links few.
densereward_test(plugin_registry_test loader unit/core/plugin_loader/plugin_registry_test.cpp)
densereward_test(pipeline_config_test config
  unit/core/config/pipeline_config_test.cpp unit/core/config/param_values_test.cpp unit/core/common/option_table_test.cpp
  unit/core/training/ablation_options_test.cpp)
densereward_test(plugins_test plugins
  unit/plugins/curves/monotonic/monotonic_curve_test.cpp unit/plugins/curves/mountain/mountain_curve_test.cpp
  unit/plugins/curves/scaled/scaled_curve_test.cpp unit/plugins/curves/dip_recover/dip_recover_curve_test.cpp
  unit/plugins/scorers/baselines/baseline_scorers_test.cpp unit/sdk/history_test.cpp
  unit/plugins/failure_modes/success/success_mode_test.cpp)
densereward_test(cli_test cli integration/cli/cli_test.cpp unit/core/cli/commands_test.cpp)
target_link_libraries(cli_test PRIVATE densereward_cli)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
target_link_libraries(cli_test PRIVATE opencv_core opencv_imgcodecs)
densereward_test(kinematics_test kinematics unit/core/kinematics/robot_kinematics_test.cpp
  unit/core/robot/robot_loader_test.cpp)
# MJCF robots against MuJoCo's own kinematics, with robosuite's Panda and gripper (from robosuite's
# wheel on PyPI, fetched once per machine into the cache by the fixture; never committed).
add_test(NAME fetch_robosuite_assets
  COMMAND bash -c "bash ${PROJECT_SOURCE_DIR}/scripts/fetch_robosuite_assets.sh > ${CMAKE_BINARY_DIR}/tests/robosuite_assets.txt")
set_tests_properties(fetch_robosuite_assets PROPERTIES LABELS assets FIXTURES_SETUP robosuite_assets TIMEOUT 600)
add_executable(mjcf_robot_test unit/core/robot/mjcf_robot_test.cpp)
target_link_libraries(mjcf_robot_test PRIVATE densereward_core mujoco::mujoco GTest::gtest GTest::gtest_main)
target_compile_definitions(mjcf_robot_test PRIVATE ${TEST_DEFINITIONS}
  DR_ROBOSUITE_ASSETS_FILE="${CMAKE_BINARY_DIR}/tests/robosuite_assets.txt")
densereward_project_warnings(mjcf_robot_test)
gtest_discover_tests(mjcf_robot_test PROPERTIES LABELS kinematics FIXTURES_REQUIRED robosuite_assets DISCOVERY_MODE PRE_TEST)
# Demonstrations recorded by robosuite (in the robosuite venv of scripts/python_env.sh, cached once per
# machine by the fixture): read, their models compiled by MuJoCo 2.2, their states replayed into the
# product's robot model and checked against robosuite's own simulation.
add_test(NAME record_robosuite_demos
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/demos/record_robosuite_demos.sh ${PROJECT_SOURCE_DIR}
    ${CMAKE_BINARY_DIR}/tests/robosuite_demos.txt)
# It needs robosuite's assets itself only through its dependents: requiring them here makes ctest
# fetch them first for every test that requires the demos (gtest_discover_tests' PROPERTIES cannot
# carry a list of two fixtures).
set_tests_properties(record_robosuite_demos PROPERTIES LABELS demos FIXTURES_SETUP robosuite_demos
  FIXTURES_REQUIRED robosuite_assets TIMEOUT 1200)
add_executable(robosuite_demos_test unit/core/demos/robosuite_demos_test.cpp unit/core/demos/demo_labeller_test.cpp
  unit/core/demos/demo_branch_test.cpp)
target_link_libraries(robosuite_demos_test PRIVATE densereward_core mujoco::mujoco GTest::gtest GTest::gtest_main)
target_include_directories(robosuite_demos_test SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(robosuite_demos_test PRIVATE ${TEST_DEFINITIONS}
  DR_ROBOSUITE_ASSETS_FILE="${CMAKE_BINARY_DIR}/tests/robosuite_assets.txt"
  DR_ROBOSUITE_DEMOS_FILE="${CMAKE_BINARY_DIR}/tests/robosuite_demos.txt")
densereward_project_warnings(robosuite_demos_test)
gtest_discover_tests(robosuite_demos_test PROPERTIES LABELS demos FIXTURES_REQUIRED robosuite_demos
  DISCOVERY_MODE PRE_TEST)
# `densereward label` on the recorded demos: labelled, events against robosuite's, bad input named.
add_test(NAME label_robosuite_demos
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/demos/label_robosuite.sh $<TARGET_FILE:densereward>
    ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/tests/robosuite_demos.txt ${CMAKE_BINARY_DIR}/tests/robosuite_assets.txt
    ${CMAKE_BINARY_DIR}/tests/label_robosuite)
set_tests_properties(label_robosuite_demos PROPERTIES LABELS demos FIXTURES_REQUIRED "robosuite_assets;robosuite_demos"
  TIMEOUT 900 COST 300)  # three and a half minutes: started early, beside the short tests
densereward_test(scene_test scene unit/core/scene/object_library_test.cpp unit/core/scene/scene_sampler_test.cpp
  unit/core/scene/body_extent_test.cpp unit/core/scene/appearance_test.cpp unit/core/scene/image_region_test.cpp)
densereward_test(planner_test planning unit/core/planning/collision_scene_test.cpp
  unit/plugins/planners/ompl/ompl_planner_test.cpp)
densereward_test(episode_test episode integration/generation/episode_test.cpp)
# Whole episodes of every mode on every engine; Simbody's smooth and collision episodes take
# minutes each: started first, so that the short tests fill the cores beside them.
set(failure_modes_test_COST 500)
densereward_test(failure_modes_test modes integration/modes/failure_modes_test.cpp)
densereward_test(mpc_test mpc unit/core/mpc/mpc_runner_test.cpp)
densereward_test(workflows_test workflows unit/core/workflows/mpc_test.cpp unit/core/workflows/bench_test.cpp
  unit/core/workflows/context_test.cpp unit/core/workflows/scene_test.cpp unit/core/workflows/shape_test.cpp)
target_link_libraries(workflows_test PRIVATE opencv_core opencv_imgcodecs)
densereward_test(explore_test modes integration/modes/explore_test.cpp)
densereward_test(evaluation_test evaluation unit/core/evaluation/evaluator_test.cpp unit/core/workflows/ablation_test.cpp
  unit/core/dataset/scene_overlap_test.cpp unit/core/evaluation/occlusion_test.cpp unit/core/dataset/candidate_groups_test.cpp
  unit/core/dataset/hdf5_reader_test.cpp unit/core/dataset/hdf5_writer_test.cpp unit/core/dataset/ee_actions_test.cpp
  unit/core/common/statistics_test.cpp
  unit/core/rl/reward_shaping_test.cpp unit/plugins/scorers/openai_vlm/openai_vlm_scorer_test.cpp)
target_link_libraries(evaluation_test PRIVATE opencv_core opencv_imgcodecs)  # the occlusion picture is read back
densereward_test(report_test report unit/core/report/html_report_test.cpp)
densereward_test(comparison_test pipeline unit/core/pipeline/source_comparison_test.cpp
  unit/core/pipeline/slot_plan_test.cpp unit/core/pipeline/fault_policy_test.cpp)
densereward_test(episode_tracker_test episode unit/core/episode/episode_tracker_test.cpp
  unit/core/episode/plausibility_test.cpp unit/core/episode/arm_session_test.cpp)
densereward_test(service_test service unit/core/service/reward_service_test.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TEST_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(service_test PRIVATE PkgConfig::TEST_HTTPLIB)
densereward_test(physics_test physics integration/engines/physics_backend_test.cpp)
densereward_test(mujoco_prefilter_test physics unit/plugins/physics/mujoco/collision_prefilter_test.cpp)
target_link_libraries(mujoco_prefilter_test PRIVATE densereward_mujoco_backend_impl)
densereward_test(renderer_test renderer integration/engines/renderer_test.cpp)
densereward_test(appearance_test renderer integration/engines/appearance_test.cpp)

# A plugin built in another directory against an installed SDK, then loaded through YAML.
add_test(NAME out_of_tree_plugin
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_BINARY_DIR}/tests/out_of_tree
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree/build_and_load.cmake)
set_tests_properties(out_of_tree_plugin PROPERTIES LABELS sdk TIMEOUT 600)

if(DENSEREWARD_BUILD_BENCHMARKS)
  # Benchmarks (not run by ctest): build/bin/mujoco_bench
  find_package(benchmark REQUIRED)
  find_package(OpenGL REQUIRED COMPONENTS EGL)
  add_executable(mujoco_bench bench/mujoco_bench.cpp)
  target_link_libraries(mujoco_bench PRIVATE densereward_core densereward_mujoco_backend_impl
    densereward_mujoco_gl_impl benchmark::benchmark)
  target_compile_definitions(mujoco_bench PRIVATE ${TEST_DEFINITIONS})
  add_dependencies(mujoco_bench densereward_mujoco densereward_mujoco_gl)
  densereward_project_warnings(mujoco_bench)
  # The three physics backends side by side: build/bin/physics_bench
  add_executable(physics_bench bench/physics_bench.cpp)
  target_link_libraries(physics_bench PRIVATE densereward_core densereward_mujoco_backend_impl
    densereward_bullet_backend_impl densereward_simbody_backend_impl benchmark::benchmark)
  target_compile_definitions(physics_bench PRIVATE ${TEST_DEFINITIONS})
  densereward_project_warnings(physics_bench)
endif()

# The house's rules from the tree: relative links of the Markdown files, the core folders'
# dependencies against CONTRIBUTING.md's list, the unit tests' mirror of the source tree.
add_test(NAME layout COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layout_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(layout PROPERTIES LABELS layout TIMEOUT 120)

add_test(NAME generate_and_read_with_h5py
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/generation/generate_and_read.sh $<TARGET_FILE:densereward>
    ${PROJECT_SOURCE_DIR}/configs/default.yaml ${CMAKE_BINARY_DIR}/tests/generated)
set_tests_properties(generate_and_read_with_h5py PROPERTIES LABELS dataset TIMEOUT 600)

add_test(NAME reward_service
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/service/service_test.py $<TARGET_FILE:densereward>
    ${PROJECT_SOURCE_DIR}/sdk/examples/reward_service_client ${FIXTURE_SCORER_DIR})
set_tests_properties(reward_service PROPERTIES LABELS service TIMEOUT 120)

# experiments/steer/mpc_scenes.py over a real MPC run: its scene table equals the scenes' averages mpc wrote.
add_test(NAME mpc_scenes_script
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/mpc/mpc_scenes_test.py $<TARGET_FILE:densereward>
    ${PROJECT_SOURCE_DIR}/configs/mpc.yaml ${PROJECT_SOURCE_DIR}/experiments/steer/mpc_scenes.py ${CMAKE_BINARY_DIR}/tests/mpc_scenes)
set_tests_properties(mpc_scenes_script PROPERTIES LABELS mpc TIMEOUT 300)

# experiments/common/protocol.py (declared scene sets, the test-once guard, the recipe digest) and the
# steer experiment's selection rule (steer_summary.py --select).
add_test(NAME experiment_protocol
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/experiments/protocol_test.py ${PROJECT_SOURCE_DIR}
    ${CMAKE_BINARY_DIR}/tests/experiment_protocol)
set_tests_properties(experiment_protocol PROPERTIES LABELS experiments TIMEOUT 60)
# experiments/steer/occlusion_stats.py: where a scorer's occlusion maps fall (the object, the
# container), counted from explain's files.
add_test(NAME occlusion_stats_script
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/experiments/occlusion_stats_test.py ${PROJECT_SOURCE_DIR}
    ${CMAKE_BINARY_DIR}/tests/occlusion_stats)
set_tests_properties(occlusion_stats_script PROPERTIES LABELS experiments TIMEOUT 60)

# The HTML report opened from file:// in headless Chromium (Debian's chromium + chromedriver,
# driven by python3-selenium).
add_test(NAME report_in_chromium
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/readers/report_test.py $<TARGET_FILE:densereward>
    ${PROJECT_SOURCE_DIR}/configs/all_modes.yaml ${CMAKE_BINARY_DIR}/tests/report)
set_tests_properties(report_in_chromium PROPERTIES LABELS report TIMEOUT 600)

# Workers, shards (by hand, mpirun, a Slurm array), merge, and resume after SIGKILL and SIGINT
# all give the dataset of one plain run.
add_test(NAME scale_workers_shards_resume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/reliability/scale_test.sh $<TARGET_FILE:densereward>
    ${PROJECT_SOURCE_DIR}/configs/all_modes.yaml ${CMAKE_BINARY_DIR}/tests/scale)
set_tests_properties(scale_workers_shards_resume PROPERTIES LABELS scale TIMEOUT 900)

# Crash isolation and fault injection (a segfaulting, aborting, hanging, memory-eating and NaN
# plugin fixture, a worker killed from outside, a full disk): only the attempt in flight is lost.
# The datasets of fixed configs and seeds equal the digests recorded in tests/fixtures/digests/
# (every engine, all six modes, workers, processes, shards, resume): a refactoring changes none.
# One test per engine, so that ctest runs them beside each other.
foreach(part mujoco bullet simbody)
  add_test(NAME behaviour_digests_${part}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/reliability/behaviour_digests.sh $<TARGET_FILE:densereward>
      ${CMAKE_BINARY_DIR}/tests/behaviour_digests_${part} ${part})
  set_tests_properties(behaviour_digests_${part} PROPERTIES LABELS dataset TIMEOUT 900)
endforeach()
# Simbody's three episodes: started first (COST) with the failure-mode episodes, so that the rest of
# the suite runs beside them.
set_tests_properties(behaviour_digests_simbody PROPERTIES TIMEOUT 1800 COST 1000)

# Robots and objects written by others (pybullet_data, from pybullet's wheel on PyPI, fetched once
# into ~/.cache/densereward): all six modes and five objects accepted with another Panda URDF, an
# arm without a gripper refused up front.
add_test(NAME registry_assets
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/assets/registry_assets.sh $<TARGET_FILE:densereward>
    ${CMAKE_BINARY_DIR}/tests/registry_assets)
set_tests_properties(registry_assets PROPERTIES LABELS assets TIMEOUT 900)

# MJCF robots by others: robosuite's Panda and gripper generating all six modes on MuJoCo; the MJCF
# the robot model cannot hold refused up front (tests/integration/assets/robosuite_robot.sh).
add_test(NAME robosuite_robot
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/assets/robosuite_robot.sh $<TARGET_FILE:densereward>
    ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/tests/robosuite_robot)
set_tests_properties(robosuite_robot PROPERTIES LABELS assets TIMEOUT 900)

# The datasets in the third-party tools that read them, in the test virtual environment
# (scripts/python_env.sh; created on first use, minutes): robomimic's SequenceDataset and train.py,
# ms-swift's load_dataset.
add_test(NAME third_party_readers
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/readers/third_party_readers.sh $<TARGET_FILE:densereward>
    ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/tests/third_party_readers)
set_tests_properties(third_party_readers PROPERTIES LABELS readers TIMEOUT 1800)

# The Python bindings and the Gymnasium environment (with the bindings built: core/python/).
if(TARGET _densereward)
  add_test(NAME python_rl_env
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/python/rl_env_test.sh $<TARGET_FILE:densereward>
      ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/python ${CMAKE_BINARY_DIR}/tests/python_rl_env)
  set_tests_properties(python_rl_env PROPERTIES LABELS python TIMEOUT 900)
endif()

add_test(NAME isolation_fault_injection
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/reliability/isolation_test.sh $<TARGET_FILE:densereward>
    ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/configs/fault_mix.yaml ${FIXTURE_FAULTS_DIR} ${CMAKE_BINARY_DIR}/tests/isolation)
set_tests_properties(isolation_fault_injection PROPERTIES LABELS isolation TIMEOUT 600)

# Shards that once crashed a fuzz harness, and those that crash libhdf5 itself: `verify` reports
# each as corrupt (it reads every shard in a child process) and never crashes.
add_test(NAME verify_damaged_shards
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/reliability/verify_damaged.sh $<TARGET_FILE:densereward>
    ${CMAKE_CURRENT_SOURCE_DIR}/fuzz ${CMAKE_BINARY_DIR}/tests/verify_damaged)
set_tests_properties(verify_damaged_shards PROPERTIES LABELS dataset TIMEOUT 300)

# (The Python package's part runs where the bindings are built; "-" skips it.)
if(TARGET _densereward)
  set(DENSEREWARD_TEST_PYTHON_PACKAGE ${CMAKE_BINARY_DIR}/python)
else()
  set(DENSEREWARD_TEST_PYTHON_PACKAGE -)
endif()
add_test(NAME damaged_data_readers
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/reliability/damaged_data_test.py
    $<TARGET_FILE:densereward> ${PROJECT_SOURCE_DIR}/configs/default.yaml ${CMAKE_BINARY_DIR}/tests/damaged_data
    ${DENSEREWARD_TEST_PYTHON_PACKAGE})
set_tests_properties(damaged_data_readers PROPERTIES LABELS dataset TIMEOUT 600)

# The learned trainer's layout of candidate groups: header-only and without libtorch, so it is built
# (and run under the sanitizers' build) even where the learned model is not.
add_executable(group_frames_test unit/plugins/scorers/learned/group_frames_test.cpp)
target_include_directories(group_frames_test PRIVATE ${PROJECT_SOURCE_DIR}/plugins/scorers/learned)
target_link_libraries(group_frames_test PRIVATE GTest::gtest GTest::gtest_main)
densereward_project_warnings(group_frames_test)
gtest_discover_tests(group_frames_test PROPERTIES LABELS learned DISCOVERY_MODE PRE_TEST)

# The learned reward model (when built): a small generated dataset and a model trained on its train
# split by the CLI are CTest fixtures the tests share; reward_net_test links the network itself.
if(DENSEREWARD_LEARNED)
  set(LEARNED_DIR ${CMAKE_BINARY_DIR}/tests/learned)
  add_test(NAME learned_dataset
    COMMAND $<TARGET_FILE:densereward> generate ${PROJECT_SOURCE_DIR}/configs/all_modes.yaml --episodes-per-mode 8
      --seed 7 --workers 2 --no-previews --overwrite --out ${LEARNED_DIR}/dataset)
  set_tests_properties(learned_dataset PROPERTIES LABELS learned FIXTURES_SETUP learned_dataset TIMEOUT 900)
  add_test(NAME learned_train_cli
    COMMAND bash -c "rm -rf model.pt model.pt.json model_checkpoints && exec \"$0\" \"$@\""
      $<TARGET_FILE:densereward> train ${LEARNED_DIR}/dataset --out model.pt --split train --epochs 6
      --checkpoints model_checkpoints --set trainer.threads=2 --set trainer.size=64 --set trainer.epoch_samples=1500
    WORKING_DIRECTORY ${LEARNED_DIR})
  set_tests_properties(learned_train_cli PROPERTIES LABELS learned FIXTURES_REQUIRED learned_dataset
    FIXTURES_SETUP learned_model TIMEOUT 900)
  # ablate with a baseline that scores no frame: n/a in its table, exit 1 naming it (tiny datasets
  # and one-epoch trainings: the mechanism, not a measurement).
  add_test(NAME ablate_unscored_evaluation
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/learned/ablate_unscored.sh $<TARGET_FILE:densereward>
      ${FIXTURE_SCORER_DIR} ${CMAKE_BINARY_DIR}/tests/ablate_unscored)
  set_tests_properties(ablate_unscored_evaluation PROPERTIES LABELS learned TIMEOUT 900)

  add_executable(learned_model_test integration/learned/learned_model_test.cpp)
  target_link_libraries(learned_model_test PRIVATE densereward_core onnx_proto GTest::gtest GTest::gtest_main)
  target_compile_definitions(learned_model_test PRIVATE ${TEST_DEFINITIONS} DR_LEARNED_DIR="${LEARNED_DIR}")
  densereward_project_warnings(learned_model_test)
  add_dependencies(learned_model_test densereward densereward_learned densereward_onnx densereward_baselines
    densereward_oracle densereward_mujoco densereward_mujoco_gl densereward_ompl densereward_antipodal
    densereward_success densereward_collision densereward_miss densereward_fall densereward_smooth
    densereward_recover densereward_monotonic densereward_mountain densereward_scaled densereward_dip_recover)
  gtest_discover_tests(learned_model_test PROPERTIES LABELS learned FIXTURES_REQUIRED learned_model
    DISCOVERY_MODE PRE_TEST)

  add_executable(reward_net_test unit/plugins/scorers/learned/reward_net_test.cpp ${PROJECT_SOURCE_DIR}/plugins/scorers/learned/reward_net.cpp)
  target_include_directories(reward_net_test PRIVATE ${PROJECT_SOURCE_DIR}/plugins/scorers/learned)
  target_link_libraries(reward_net_test PRIVATE densereward_reward_inputs ${TORCH_LIBRARIES} onnx GTest::gtest
    GTest::gtest_main)
  target_compile_options(reward_net_test PRIVATE ${TORCH_CXX_FLAGS})
  get_target_property(_torch_includes torch INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(reward_net_test SYSTEM PRIVATE ${_torch_includes})
  densereward_project_warnings(reward_net_test)
  gtest_discover_tests(reward_net_test PROPERTIES LABELS learned DISCOVERY_MODE PRE_TEST)

  # Benchmark (not run by ctest): build/bin/learned_bench
  if(DENSEREWARD_BUILD_BENCHMARKS)
    add_executable(learned_bench bench/learned_bench.cpp)
    target_link_libraries(learned_bench PRIVATE densereward_core benchmark::benchmark)
    target_compile_definitions(learned_bench PRIVATE ${TEST_DEFINITIONS})
    add_dependencies(learned_bench densereward_learned densereward_onnx)
    densereward_project_warnings(learned_bench)
  endif()
endif()
