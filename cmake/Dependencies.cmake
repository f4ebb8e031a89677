# Finds Debian's packages through their CMake config files and exposes each as
# an imported target: Eigen3::Eigen, marl_ik::orocos_kdl, urdfdom::urdfdom_model,
# console_bridge::console_bridge, marl_ik::kdl_parser (and GTest, benchmark).
# The core's own dependencies are found by marl_ikDependencies.cmake, which the
# installed package config uses too.

include(${CMAKE_CURRENT_LIST_DIR}/marl_ikDependencies.cmake)

if(MARL_IK_BUILD_TESTS)
  find_package(GTest REQUIRED CONFIG)
endif()
if(MARL_IK_BUILD_BENCH)
  find_package(benchmark REQUIRED CONFIG)
endif()
