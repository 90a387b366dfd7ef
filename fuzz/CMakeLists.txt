# The fuzz targets (docs/fuzzing.md). Their bodies (common/Targets.h) are one library: with OMPL_MAV_FUZZ
# one libFuzzer executable each links it (fuzz_problem_file, fuzz_octomap, fuzz_command_line,
# fuzz_planning); otherwise fuzz_replay does, which ctest runs over the seed corpora and the regression
# inputs, next to soak_test (the long-running memory, descriptor and thread checks; a short run is in ctest).
# The normal build makes those only with the tests and the demos (the sanitizer builds of .ci/run leave the
# demos out).
if(NOT OMPL_MAV_FUZZ AND NOT (OMPL_MAV_BUILD_TESTS AND OMPL_MAV_BUILD_DEMOS))
  return()
endif()
file(GLOB OMPL_MAV_FUZZ_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/targets/cli/*.cpp")
add_library(ompl_mav_fuzz_targets STATIC common/Targets.cpp targets/ProblemFile.cpp targets/OctoMap.cpp
  targets/CommandLine.cpp targets/Planning.cpp ${OMPL_MAV_FUZZ_CLI_SOURCES}
  ${PROJECT_SOURCE_DIR}/demos/common/CommandLine.cpp)
target_include_directories(ompl_mav_fuzz_targets PRIVATE ${PROJECT_SOURCE_DIR}/demos)
target_link_libraries(ompl_mav_fuzz_targets PUBLIC ompl_mav)
ompl_mav_warnings(ompl_mav_fuzz_targets)

set(OMPL_MAV_FUZZ_TARGETS problem_file:problemFile octomap:octoMap command_line:commandLine planning:planning)
if(OMPL_MAV_FUZZ)
  set(targets)
  foreach(pair ${OMPL_MAV_FUZZ_TARGETS})
    string(REPLACE ":" ";" pair ${pair})
    list(GET pair 0 name)
    list(GET pair 1 function)
    add_executable(fuzz_${name} common/entry.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE OMPL_MAV_FUZZ_TARGET=${function})
    target_link_libraries(fuzz_${name} PRIVATE ompl_mav_fuzz_targets)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    ompl_mav_warnings(fuzz_${name})
    list(APPEND targets fuzz_${name})
  endforeach()
  add_custom_target(fuzz_targets DEPENDS ${targets})
else()
  add_executable(fuzz_replay common/replay.cpp)
  target_link_libraries(fuzz_replay PRIVATE ompl_mav_fuzz_targets)
  ompl_mav_warnings(fuzz_replay)
  foreach(pair ${OMPL_MAV_FUZZ_TARGETS})
    string(REPLACE ":" ";" pair ${pair})
    list(GET pair 0 name)
    add_test(NAME FuzzReplay.${name} COMMAND fuzz_replay ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
      ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endforeach()
  add_executable(soak_test soak/soak_test.cpp)
  target_link_libraries(soak_test PRIVATE ompl_mav ompl_mav_cli)
  ompl_mav_warnings(soak_test)
  add_test(NAME Soak.Short COMMAND soak_test --solves 300 --flights 4)
endif()
