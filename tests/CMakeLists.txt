# Every tests/<Name>.cpp is a GoogleTest executable test_<Name>, its cases registered with ctest.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB OMPL_MAV_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
# The command line of the executables (demos/common) is built with the demos.
if(NOT TARGET ompl_mav_cli)
  list(FILTER OMPL_MAV_TESTS EXCLUDE REGEX "/CommandLine\\.cpp$")
endif()
foreach(src ${OMPL_MAV_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(test_${name} ${src})
  target_link_libraries(test_${name} PRIVATE ompl_mav GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${name} PRIVATE OMPL_MAV_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  ompl_mav_warnings(test_${name})
  if(name STREQUAL "CommandLine")
    target_link_libraries(test_${name} PRIVATE ompl_mav_cli)
  endif()
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# A separate project installs nothing but find_package(ompl_mav) and links ompl_mav::ompl_mav.
string(REPLACE ";" " " OMPL_MAV_SANITIZER_STRING "${OMPL_MAV_SANITIZER_FLAGS}")
add_test(NAME ConsumerBuild.FindPackageAndLink
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer-check
    -DSANITIZER_FLAGS=${OMPL_MAV_SANITIZER_STRING}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check.cmake)
set_tests_properties(ConsumerBuild.FindPackageAndLink PROPERTIES TIMEOUT 900)

# The paths, programs and links README.md and docs/*.md name exist (tests/check_docs.py).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME Docs.ReferencesExist COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py ${PROJECT_SOURCE_DIR})
endif()

# Every executable's command line: --help, bad values and their exit status (built with the demos).
if(TARGET mav_plan)
  add_test(NAME CommandLine.Executables
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/command_line_check.sh $<TARGET_FILE_DIR:mav_plan>)
  set_tests_properties(CommandLine.Executables PROPERTIES TIMEOUT 300)
endif()

# Sharded benchmark runs against the whole run, the merge, resume and output errors (mav_benchmark).
if(TARGET mav_benchmark)
  add_test(NAME MavBenchmark.ShardsMatchWholeRun
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shards_check.sh $<TARGET_FILE_DIR:mav_benchmark> ${PROJECT_SOURCE_DIR})
  set_tests_properties(MavBenchmark.ShardsMatchWholeRun PROPERTIES TIMEOUT 300)
endif()
if(TARGET bench_flight)
  add_test(NAME BenchFlight.ShardsMerge
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/flight_shards_check.sh $<TARGET_FILE_DIR:bench_flight>)
  set_tests_properties(BenchFlight.ShardsMerge PROPERTIES TIMEOUT 300)
endif()

# Benchmark campaigns (docs/benchmarks.md, "Campaigns on many machines"), label `campaign` (ctest -LE
# campaign leaves them out): the Debian package built, extracted and run (tests/package_check.sh, ~40 s,
# needs dpkg-dev), a single-node Slurm cluster (tests/slurm_check.sh; skipped unless slurm-wlm and munge
# are installed) and GNU parallel (tests/parallel_check.sh; skipped without parallel). Not with sanitizers.
if(TARGET mav_benchmark AND NOT OMPL_MAV_SANITIZER_FLAGS)
  add_test(NAME Campaign.DebianPackage
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_check.sh ${CMAKE_BINARY_DIR} ${PROJECT_VERSION})
  add_test(NAME Campaign.SlurmCluster
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_check.sh $<TARGET_FILE_DIR:mav_benchmark>)
  add_test(NAME Campaign.GnuParallel
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/parallel_check.sh $<TARGET_FILE_DIR:mav_benchmark>)
  set_tests_properties(Campaign.DebianPackage Campaign.SlurmCluster Campaign.GnuParallel PROPERTIES
    LABELS campaign TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

# The speed-over-time plot of a flight (scripts/plot_flight_speed.py) on a real mav_fly flight.
if(TARGET mav_fly AND NOT OMPL_MAV_SANITIZER_FLAGS)
  add_test(NAME Scripts.PlotFlightSpeed
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_flight_speed_check.sh $<TARGET_FILE_DIR:mav_fly>)
  set_tests_properties(Scripts.PlotFlightSpeed PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

# Hostile inputs: every option of every executable and every problem-file key with bad values
# (tests/hostile_inputs.py, docs/reliability.md).
if(TARGET mav_plan AND Python3_Interpreter_FOUND)
  add_test(NAME Reliability.HostileInputs
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/hostile_inputs.py $<TARGET_FILE_DIR:mav_plan>)
  set_tests_properties(Reliability.HostileInputs PROPERTIES TIMEOUT 900)
endif()
