# Every demos/<name>.cpp is an executable <name>; shared code belongs in the library.
find_package(benchmark REQUIRED)
file(GLOB OMPL_MAV_DEMOS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(src ${OMPL_MAV_DEMOS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ompl_mav benchmark::benchmark)
  ompl_mav_warnings(${name})
endforeach()
