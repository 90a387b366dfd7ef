cmake_minimum_required(VERSION 3.16)
project(ompl_mav VERSION 0.1.0 DESCRIPTION "Motion planning for multirotor aerial vehicles, as an OMPL plugin" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OMPL_MAV_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OMPL_MAV_TSAN "Build with ThreadSanitizer" OFF)
option(OMPL_MAV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(OMPL_MAV_BUILD_DEMOS "Build the demos and benchmarks" ON)
option(OMPL_MAV_FUZZ "Build the libFuzzer targets in fuzz/ under ASan+UBSan (clang only; docs/fuzzing.md)" OFF)
if(OMPL_MAV_ASAN AND OMPL_MAV_TSAN)
  message(FATAL_ERROR "OMPL_MAV_ASAN and OMPL_MAV_TSAN cannot be combined")
endif()

# The Python module (python/, docs/python.md), built for the interpreter that has Debian's NumPy:
# /usr/bin/python3 unless -DPython3_EXECUTABLE=... names another. On by default when pybind11 and NumPy
# are found for it; off under the sanitizers (an instrumented module cannot load into the interpreter).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the tests, the docs check and the module")
endif()
set(OMPL_MAV_PYTHON_DEFAULT OFF)
if(NOT OMPL_MAV_ASAN AND NOT OMPL_MAV_TSAN)
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
  find_package(pybind11 CONFIG QUIET)
  if(Python3_Development.Module_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
    set(OMPL_MAV_PYTHON_DEFAULT ON)
  endif()
endif()
option(OMPL_MAV_PYTHON "Build the Python module ompl_mav (pybind11)" ${OMPL_MAV_PYTHON_DEFAULT})

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(ompl_mavDependencies)
include(ompl_mavWarnings)

if(OMPL_MAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR OMPL_MAV_ASAN OR OMPL_MAV_TSAN)
    message(FATAL_ERROR "OMPL_MAV_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++-14) and no other sanitizer option")
  endif()
  # CMAKE_BUILD_TYPE=Fuzz (scripts/fuzz.sh): -O1 and line tables only, a cheaper build; assertions stay on.
  set(OMPL_MAV_SANITIZER_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  set(CMAKE_CXX_FLAGS_FUZZ "-O1 -gline-tables-only")
  add_compile_options(${OMPL_MAV_SANITIZER_FLAGS})
  add_link_options(${OMPL_MAV_SANITIZER_FLAGS})
elseif(OMPL_MAV_ASAN)
  set(OMPL_MAV_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
elseif(OMPL_MAV_TSAN)
  set(OMPL_MAV_SANITIZER_FLAGS -fsanitize=thread -fno-omit-frame-pointer)
endif()
if(OMPL_MAV_SANITIZER_FLAGS AND NOT OMPL_MAV_FUZZ)
  add_compile_options(${OMPL_MAV_SANITIZER_FLAGS} -g)
  add_link_options(${OMPL_MAV_SANITIZER_FLAGS})
endif()

# One library; each stage's sources live in src/<stage>/ (docs/architecture.md).
file(GLOB_RECURSE OMPL_MAV_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
# Development aid: leave out sources matching a regex (e.g. a stage someone is still writing).
set(OMPL_MAV_EXCLUDE_SOURCES "" CACHE STRING "Regex of library sources to leave out (development only)")
if(OMPL_MAV_EXCLUDE_SOURCES)
  list(FILTER OMPL_MAV_SOURCES EXCLUDE REGEX "${OMPL_MAV_EXCLUDE_SOURCES}")
endif()
add_library(ompl_mav ${OMPL_MAV_SOURCES})
add_library(ompl_mav::ompl_mav ALIAS ompl_mav)
target_include_directories(ompl_mav PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ompl_mav PUBLIC ${OMPL_MAV_DEPENDENCY_TARGETS})
# Boost 1.74 headers used by Boost.Graph and Boost.Geometry include deprecated Boost headers; the
# pragma notes they print are not ours to fix.
target_compile_definitions(ompl_mav PUBLIC OMPL_MAV_VERSION="${PROJECT_VERSION}" BOOST_ALLOW_DEPRECATED_HEADERS)
ompl_mav_warnings(ompl_mav)

if(OMPL_MAV_BUILD_DEMOS)
  add_subdirectory(demos)
endif()
if(OMPL_MAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OMPL_MAV_PYTHON AND NOT OMPL_MAV_SANITIZER_FLAGS)
  add_subdirectory(python)
elseif(OMPL_MAV_PYTHON)
  message(STATUS "ompl_mav: the Python module is not built under the sanitizers")
endif()
# The fuzz targets (OMPL_MAV_FUZZ) and, in every build with tests, their regression replay (fuzz_replay).
add_subdirectory(fuzz)

# The API reference from the header comments (not part of `all`): cmake --build build --target doc
# writes build/doc/html/index.html and fails on any Doxygen warning.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(OMPL_MAV_DOC_DIR ${CMAKE_BINARY_DIR}/doc)
  configure_file(docs/Doxyfile.in ${CMAKE_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(doc COMMAND Doxygen::doxygen ${CMAKE_BINARY_DIR}/Doxyfile
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} COMMENT "API reference in ${OMPL_MAV_DOC_DIR}/html" VERBATIM)
endif()

# Installation: headers, library and a relocatable package config.
include(CMakePackageConfigHelpers)
install(TARGETS ompl_mav EXPORT ompl_mavTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(OMPL_MAV_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ompl_mav)
install(EXPORT ompl_mavTargets NAMESPACE ompl_mav:: DESTINATION ${OMPL_MAV_CMAKE_DIR})
configure_package_config_file(cmake/ompl_mavConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ompl_mavConfig.cmake INSTALL_DESTINATION ${OMPL_MAV_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ompl_mavConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ompl_mavConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/ompl_mavConfigVersion.cmake
  cmake/ompl_mavDependencies.cmake DESTINATION ${OMPL_MAV_CMAKE_DIR})
# The campaign scripts (docs/benchmarks.md, "Campaigns on many machines") next to the problem files.
install(PROGRAMS scripts/slurm_benchmark.sh scripts/parallel_benchmark.sh scripts/merge_benchmark.py
  scripts/plot_benchmark.py DESTINATION ${CMAKE_INSTALL_DATADIR}/ompl_mav)
install(FILES scripts/campaign_common.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/ompl_mav)
install(DIRECTORY demos/problems DESTINATION ${CMAKE_INSTALL_DATADIR}/ompl_mav)
include(ompl_mavPackaging)
