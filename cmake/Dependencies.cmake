# Finds Debian's packages through their CMake config files and exposes each as
# an imported target: Eigen3::Eigen, marl_ik::orocos_kdl, urdfdom::urdfdom_model,
# console_bridge::console_bridge, marl_ik::kdl_parser (and GTest, benchmark).

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(orocos_kdl REQUIRED CONFIG)
find_package(urdfdom REQUIRED CONFIG)
find_package(console_bridge REQUIRED CONFIG)

# orocos_kdl's config gives a plain library name; wrap it in a target.
if(NOT TARGET marl_ik::orocos_kdl)
  add_library(marl_ik::orocos_kdl INTERFACE IMPORTED)
  target_include_directories(marl_ik::orocos_kdl INTERFACE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(marl_ik::orocos_kdl INTERFACE ${orocos_kdl_LIBRARIES})
endif()

# Debian's kdl_parser config is catkin-generated. It pulls in the ROS `urdf`
# package, whose ament_cmake dependency runs a Python script at configure time
# that imports `ament_package`. Debian installs that module for the system
# Python only; when CMake runs under another interpreter (pip's build env, a
# pyenv Python), point it at Debian's copy for the duration of the configure.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_EXECUTABLE)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import ament_package"
                  RESULT_VARIABLE _marl_ik_ament OUTPUT_QUIET ERROR_QUIET)
  if(NOT _marl_ik_ament EQUAL 0 AND EXISTS /usr/lib/python3/dist-packages/ament_package)
    set(ENV{PYTHONPATH} "/usr/lib/python3/dist-packages")
  endif()
endif()
find_package(kdl_parser REQUIRED CONFIG)

# kdl_parser's config lists every transitive ROS library; the core needs only
# libkdl_parser itself (it carries its own runtime dependencies).
if(NOT TARGET marl_ik::kdl_parser)
  set(_marl_ik_kdl_parser_lib "")
  foreach(_lib IN LISTS kdl_parser_LIBRARIES)
    if(_lib MATCHES "libkdl_parser\\.so$")
      set(_marl_ik_kdl_parser_lib "${_lib}")
    endif()
  endforeach()
  if(NOT _marl_ik_kdl_parser_lib)
    message(FATAL_ERROR "kdl_parser was found but its library is not in kdl_parser_LIBRARIES: ${kdl_parser_LIBRARIES}")
  endif()
  add_library(marl_ik::kdl_parser INTERFACE IMPORTED)
  target_include_directories(marl_ik::kdl_parser INTERFACE ${kdl_parser_INCLUDE_DIRS})
  target_link_libraries(marl_ik::kdl_parser INTERFACE "${_marl_ik_kdl_parser_lib}" marl_ik::orocos_kdl)
endif()

if(MARL_IK_BUILD_TESTS)
  find_package(GTest REQUIRED CONFIG)
endif()
if(MARL_IK_BUILD_BENCH)
  find_package(benchmark REQUIRED CONFIG)
endif()
