# An outside project that uses the installed marl_ik package (see ../check_install.cmake).
cmake_minimum_required(VERSION 3.18)
project(marl_ik_consumer LANGUAGES CXX)

find_package(marl_ik 0.1 CONFIG REQUIRED)
# the package and its headers come from the install prefix, not from the source tree
get_target_property(_includes marl_ik::core INTERFACE_INCLUDE_DIRECTORIES)
foreach(_path IN ITEMS "${marl_ik_DIR}" ${_includes})
  string(FIND "${_path}" "${EXPECTED_PREFIX}/" _at)
  if(NOT _at EQUAL 0)
    message(FATAL_ERROR "marl_ik::core uses ${_path}, outside the install prefix ${EXPECTED_PREFIX}")
  endif()
endforeach()

add_executable(solve_planar "${EXAMPLE}")
target_link_libraries(solve_planar PRIVATE marl_ik::core)
