# Finds ompl_mav's dependencies through their own CMake configs and sets OMPL_MAV_DEPENDENCY_TARGETS.
# Installed with the package, so a consumer's find_package(ompl_mav) finds exactly the same things.
include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ccd REQUIRED)
find_package(octomap REQUIRED)
find_package(fcl 0.6 REQUIRED)
find_package(ompl 1.5 REQUIRED)
find_package(dynamicEDT3D REQUIRED)
find_package(Boost 1.71 REQUIRED COMPONENTS program_options serialization filesystem system)
find_package(Threads REQUIRED)

# OMPL 1.5's config sets variables but no target: wrap them in one.
if(NOT TARGET ompl_mav::ompl)
  add_library(ompl_mav::ompl INTERFACE IMPORTED)
  set_target_properties(ompl_mav::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
endif()

set(OMPL_MAV_DEPENDENCY_TARGETS
  ompl_mav::ompl fcl ccd octomap octomath dynamicedt3d Eigen3::Eigen
  Boost::boost Boost::program_options Boost::serialization Boost::filesystem Boost::system Threads::Threads)
