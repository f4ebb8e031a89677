# The dependencies of marl_ik::core, found through the config files of Debian's
# packages: Eigen3::Eigen, orocos_kdl, urdfdom, console_bridge and kdl_parser,
# with marl_ik::orocos_kdl and marl_ik::kdl_parser wrapping the two that give
# plain library names. Used by this project's build (cmake/Dependencies.cmake)
# and installed beside marl_ikConfig.cmake, which includes it after setting
# MARL_IK_FIND_DEPENDENCY (find_dependency instead of find_package REQUIRED).

if(MARL_IK_FIND_DEPENDENCY)
  include(CMakeFindDependencyMacro)
  macro(_marl_ik_find)
    find_dependency(${ARGV})
  endmacro()
else()
  macro(_marl_ik_find)
    find_package(${ARGV} REQUIRED)
  endmacro()
endif()

_marl_ik_find(Eigen3 3.3 NO_MODULE)
_marl_ik_find(orocos_kdl CONFIG)
_marl_ik_find(urdfdom CONFIG)
_marl_ik_find(console_bridge CONFIG)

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
_marl_ik_find(kdl_parser CONFIG)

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
