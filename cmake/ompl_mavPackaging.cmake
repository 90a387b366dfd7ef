# The Debian package of ompl_mav (`cpack -G DEB` in the build directory): the library, its headers and
# CMake config, the executables a benchmark campaign runs and the campaign scripts (share/ompl_mav/).
# Its version is the project()'s, the one source of the version that the CMake config
# (ompl_mavConfigVersion.cmake) and the executables (OMPL_MAV_VERSION) also carry.
#
# Depends: the shared libraries the executables link, found by dpkg-shlibdeps (Debian's dpkg-dev), and
# python3 for the merge script. Recommends: what the merge and its plots run (ompl_benchmark_statistics
# is in ompl-demos). Suggests: the -dev packages that find_package(ompl_mav) needs to build against it.
set(CPACK_PACKAGE_NAME ompl-mav)
set(CPACK_PACKAGE_VENDOR "ompl_mav")
set(CPACK_PACKAGE_CONTACT "ompl_mav maintainers <ompl-mav@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "ompl-demos, sqlite3, python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "libompl-dev, libfcl-dev, libccd-dev, liboctomap-dev, libdynamicedt3d-dev, libeigen3-dev, libboost-dev, \
libboost-program-options-dev, libboost-serialization-dev, libboost-filesystem-dev, libboost-system-dev")
find_program(OMPL_MAV_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(NOT OMPL_MAV_DPKG_SHLIBDEPS)
  message(STATUS "dpkg-shlibdeps (dpkg-dev) not found: `cpack -G DEB` will fail to list the dependencies")
endif()
include(CPack)
