# The Python module ompl_mav (pybind11), built for Python3_EXECUTABLE (top-level CMakeLists.txt). It is
# written to build/python/ with its type stub, so PYTHONPATH=build/python imports it without installing.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 CONFIG REQUIRED)

set(OMPL_MAV_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
# NO_EXTRAS: no link-time optimisation (a serial LTO link of the whole library takes a minute).
pybind11_add_module(ompl_mav_python NO_EXTRAS src/Module.cpp src/Pipeline.cpp)
set_target_properties(ompl_mav_python PROPERTIES OUTPUT_NAME ompl_mav LIBRARY_OUTPUT_DIRECTORY ${OMPL_MAV_PYTHON_DIR})
target_link_libraries(ompl_mav_python PRIVATE ompl_mav)
ompl_mav_warnings(ompl_mav_python)
add_custom_command(TARGET ompl_mav_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/ompl_mav.pyi ${OMPL_MAV_PYTHON_DIR}/ompl_mav.pyi)

# The prefix's site directory of that interpreter: the one on its sys.path under the prefix
# (Debian: lib/python3.11/dist-packages under /usr/local), else lib/pythonX.Y/site-packages.
execute_process(
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/site_dir.py ${CMAKE_INSTALL_PREFIX}
  OUTPUT_VARIABLE OMPL_MAV_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
set(OMPL_MAV_PYTHON_INSTALL_DIR ${OMPL_MAV_PYTHON_SITE} CACHE STRING "Where the module is installed (relative to the prefix)")
install(TARGETS ompl_mav_python LIBRARY DESTINATION ${OMPL_MAV_PYTHON_INSTALL_DIR})
install(FILES ompl_mav.pyi DESTINATION ${OMPL_MAV_PYTHON_INSTALL_DIR})

if(OMPL_MAV_BUILD_TESTS)
  # The C++ reference the tests compare the module with (the same steps through the library).
  add_executable(python_reference tests/reference.cpp)
  target_link_libraries(python_reference PRIVATE ompl_mav)
  ompl_mav_warnings(python_reference)
  file(GLOB OMPL_MAV_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test ${OMPL_MAV_PYTHON_TESTS})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME Python.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test})
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${OMPL_MAV_PYTHON_DIR};OMPL_MAV_REFERENCE=$<TARGET_FILE:python_reference>;OMPL_MAV_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMPL_MAV_BUILD_DIR=${CMAKE_BINARY_DIR}")
  endforeach()
endif()
