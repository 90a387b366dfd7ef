# Every demos/<name>.cpp is an executable <name>; shared code belongs in the library, and the command line
# shared by the executables (demos/common/) in ompl_mav_cli.
find_package(benchmark REQUIRED)
add_library(ompl_mav_cli STATIC common/CommandLine.cpp)
target_include_directories(ompl_mav_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ompl_mav_cli PUBLIC ompl_mav)
ompl_mav_warnings(ompl_mav_cli)

file(GLOB OMPL_MAV_DEMOS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(src ${OMPL_MAV_DEMOS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ompl_mav_cli ompl_mav benchmark::benchmark)
  ompl_mav_warnings(${name})
endforeach()

# The executables a benchmark or flight campaign runs are installed (and packaged: cpack -G DEB); the
# micro-benchmarks and make_storey_map are development tools.
install(TARGETS mav_benchmark mav_plan mav_fly bench_flight parallel_plan_compare
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
