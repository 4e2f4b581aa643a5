# Fuzz harnesses, one per input the product takes from outside (tests/fuzz/README.md). With
# -DDENSEREWARD_FUZZ=ON (clang; scripts/fuzz.sh) they are libFuzzer executables; in every other
# build each is linked with replay_main.cpp and ctest runs it over its committed corpus and the
# inputs that once crashed it (regressions/), so those stay fixed without clang.
find_package(nlohmann_json REQUIRED)
set(DENSEREWARD_FUZZ_HARNESSES config urdf scene mesh hdf5_reader swift_export service_request service_http demo_mjcf)
set(DENSEREWARD_FUZZ_HARNESSES ${DENSEREWARD_FUZZ_HARNESSES} PARENT_SCOPE)
foreach(h ${DENSEREWARD_FUZZ_HARNESSES})
  if(DENSEREWARD_FUZZ)
    add_executable(fuzz_${h} fuzz_${h}.cpp)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${h} fuzz_${h}.cpp replay_main.cpp)
    add_test(NAME fuzz_replay_${h}
      COMMAND fuzz_${h} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h})
    set_tests_properties(fuzz_replay_${h} PROPERTIES LABELS fuzz
      ENVIRONMENT "DENSEREWARD_PLUGIN_PATH=${DENSEREWARD_PLUGIN_OUTPUT_DIR}")
  endif()
  target_link_libraries(fuzz_${h} PRIVATE densereward_core nlohmann_json::nlohmann_json)
  target_compile_definitions(fuzz_${h} PRIVATE DENSEREWARD_FUZZ_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
  densereward_project_warnings(fuzz_${h})
endforeach()
