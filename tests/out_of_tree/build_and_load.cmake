# Installs DenseReward into a prefix inside the build tree, builds sdk/examples/smoothstep_curve
# as a separate CMake project that sees only that prefix, then loads the result through YAML with
# the installed CLI. Run by ctest (test "out_of_tree_plugin").
set(prefix "${WORK_DIR}/prefix")
set(plugin_build "${WORK_DIR}/smoothstep_build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}${err}" PARENT_SCOPE)
endfunction()

run_step("install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
# Configure with only the installed prefix: no path into the source tree.
run_step("configure example" ${CMAKE_COMMAND} -S "${prefix}/share/densereward/examples/smoothstep_curve"
  -B "${plugin_build}" -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
  -DCMAKE_BUILD_TYPE=Release)
run_step("build example" ${CMAKE_COMMAND} --build "${plugin_build}")

set(so "${plugin_build}/densereward_smoothstep.so")
if(NOT EXISTS "${so}")
  message(FATAL_ERROR "the example build did not produce ${so}")
endif()

# The installed CLI lists the example plugin from its directory...
run_step("plugins list" "${prefix}/bin/densereward" plugins list --plugin-path "${plugin_build}")
if(NOT step_output MATCHES "smoothstep +reward_curve +smoothstep@1.0.0")
  message(FATAL_ERROR "plugins list does not show the example plugin:\n${step_output}")
endif()

# ...and a YAML file selects it by library path, with a parameter it declared. The file lies beside
# the installed configs, whose robot and object library its defaults name (config check builds the
# world as generate does).
set(configs "${prefix}/share/densereward/configs")
file(WRITE "${configs}/oot.yaml" "schema_version: 1\nmodes:\n  - plugin: success\n    curve: { plugin: smoothstep, library: ${so}, sharpness: 2 }\n")
run_step("config check" "${prefix}/bin/densereward" config check "${configs}/oot.yaml")
run_step("config show" "${prefix}/bin/densereward" config show "${configs}/oot.yaml")
if(NOT step_output MATCHES "sharpness: 2")
  message(FATAL_ERROR "the effective config lacks the plugin's parameter:\n${step_output}")
endif()

# A value out of the declared range is refused with the file and line.
file(WRITE "${configs}/bad.yaml" "schema_version: 1\nmodes:\n  - plugin: success\n    curve: { plugin: smoothstep, library: ${so}, sharpness: 9 }\n")
execute_process(COMMAND "${prefix}/bin/densereward" config check "${configs}/bad.yaml"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "bad.yaml:4:[0-9]+: bad value for 'sharpness'")
  message(FATAL_ERROR "expected exit 2 with file:line for sharpness 9, got ${rc}:\n${out}${err}")
endif()
# A seventh failure mode from outside the tree: built the same way, selected by YAML alone, and
# generating a real episode with its own perturbation, validity check and curve.
set(slip_build "${WORK_DIR}/slip_build")
run_step("configure slip" ${CMAKE_COMMAND} -S "${prefix}/share/densereward/examples/slip_mode"
  -B "${slip_build}" -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=Release)
run_step("build slip" ${CMAKE_COMMAND} --build "${slip_build}")
set(slip "${slip_build}/densereward_slip.so")
run_step("generate slip" "${prefix}/bin/densereward" generate "${prefix}/share/densereward/configs/default.yaml"
  --set "modes=[{plugin: slip, library: ${slip}}]" --episodes 1 --no-previews --out "${WORK_DIR}/slip_dataset")
if(NOT step_output MATCHES "\\| slip \\| 1 \\|")
  message(FATAL_ERROR "the slip mode did not produce its episode:\n${step_output}")
endif()
# The same library's `beside` mode moves the Transport segment's goal in on_plan_request: the object
# is set down beside the container (a release_away event), and the episode is accepted.
run_step("generate beside" "${prefix}/bin/densereward" generate "${prefix}/share/densereward/configs/default.yaml"
  --set "modes=[{plugin: beside, library: ${slip}}]" --episodes 1 --no-previews --out "${WORK_DIR}/beside_dataset")
if(NOT step_output MATCHES "\\| beside \\| 1 \\|")
  message(FATAL_ERROR "the beside mode did not produce its episode:\n${step_output}")
endif()
# An example written from the SDK's docs alone (sdk/examples/push_mode) that moves the hand somewhere
# new: it drives the arm from the geometry EpisodeContext gives and pushes the object across the table.
set(push_build "${WORK_DIR}/push_build")
run_step("configure push" ${CMAKE_COMMAND} -S "${prefix}/share/densereward/examples/push_mode"
  -B "${push_build}" -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=Release)
run_step("build push" ${CMAKE_COMMAND} --build "${push_build}")
run_step("generate push" "${prefix}/bin/densereward" generate "${prefix}/share/densereward/configs/default.yaml"
  --set "modes=[{plugin: push, library: ${push_build}/densereward_push.so}]" --episodes 1 --no-previews
  --out "${WORK_DIR}/push_dataset")
if(NOT step_output MATCHES "\\| push \\| 1 \\|")
  message(FATAL_ERROR "the push mode did not produce its episode:\n${step_output}")
endif()
# The installed openai_vlm scorer finds the shipped prompt in the installed share/densereward
# (not in the source tree it was built from): the prompt there is marked, and the request a
# stand-in server receives from an evaluation run outside both trees carries the mark.
file(APPEND "${configs}/prompts/reward_prompt.txt" "\nINSTALLED-PROMPT-MARK\n")
set(log "${WORK_DIR}/vlm_requests.jsonl")
file(WRITE "${WORK_DIR}/vlm_eval.sh" "cd \"$1\"
python3 \"$2/tests/fixtures/servers/fake_openai_server.py\" --log vlm_requests.jsonl > port.txt &
server=$!
for i in $(seq 50); do [ -s port.txt ] && break; sleep 0.1; done
\"$3/bin/densereward\" eval slip_dataset --scorer openai_vlm --set scorer.url=http://127.0.0.1:$(cat port.txt) --out vlm_eval
rc=$?
kill $server
exit $rc
")
run_step("eval with openai_vlm" bash "${WORK_DIR}/vlm_eval.sh" "${WORK_DIR}" "${SOURCE_DIR}" "${prefix}")
file(READ "${log}" requests)
if(NOT requests MATCHES "INSTALLED-PROMPT-MARK")
  message(FATAL_ERROR "the installed openai_vlm did not send the installed prompt:\n${step_output}")
endif()
# The installed Python package (when the bindings were built), run from outside both trees with the
# test environment's Python: its module finds the installed core library, the plugins beside it
# (an alias link among them: time_linear lives in the baselines library) and the installed configs.
set(package "${prefix}/lib/python3/dist-packages")
if(EXISTS "${package}/densereward")
  run_step("test python" bash "${SOURCE_DIR}/scripts/python_env.sh")
  string(STRIP "${step_output}" venv_python)
  string(REGEX REPLACE ".*\n" "" venv_python "${venv_python}")
  file(WRITE "${WORK_DIR}/installed_package.py" "import sys
import densereward
prefix = sys.argv[1]
assert densereward.__file__.startswith(prefix), densereward.__file__
assert densereward.default_config().startswith(prefix), densereward.default_config()
env = densereward.Env(reward='dense')
obs, info = env.reset(seed=1)
obs, reward, *_ = env.step([0, 0, -1, -1])
assert 0 <= reward <= 1 and info['phase'] == 'reach', (reward, info)
assert densereward.Scorer('time_linear').score('', frame_index=1, episode_length=3) == 0.5
print('installed package: ok')
")
  run_step("installed python package" ${CMAKE_COMMAND} -E chdir "${WORK_DIR}" ${CMAKE_COMMAND} -E env
    "PYTHONPATH=${package}" ${venv_python} "${WORK_DIR}/installed_package.py" "${prefix}")
  if(NOT step_output MATCHES "installed package: ok")
    message(FATAL_ERROR "the installed Python package did not run:\n${step_output}")
  endif()
endif()
message(STATUS "out-of-tree plugins built against the installed SDK and loaded through YAML")
