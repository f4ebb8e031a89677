cmake_minimum_required(VERSION 3.18)

# One version source: pyproject.toml. scikit-build-core passes it in; a plain
# CMake build (ctest, benchmarks) reads it from the file.
if(NOT DEFINED SKBUILD_PROJECT_VERSION)
  file(READ "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _pyproject)
  string(REGEX MATCH "\nversion = \"([0-9]+\\.[0-9]+\\.[0-9]+)\"" _ "${_pyproject}")
  set(SKBUILD_PROJECT_VERSION "${CMAKE_MATCH_1}")
  set(SKBUILD_PROJECT_NAME marl_ik_cpp)
endif()
project(${SKBUILD_PROJECT_NAME} VERSION ${SKBUILD_PROJECT_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(SKBUILD)
  set(_marl_ik_default_python ON)
  set(_marl_ik_default_tests OFF)
else()
  set(_marl_ik_default_python OFF)
  set(_marl_ik_default_tests ON)
endif()
option(MARL_IK_BUILD_PYTHON "Build the Python module _core" ${_marl_ik_default_python})
option(MARL_IK_BUILD_APPS "Build the marl_ik executable" ON)
option(MARL_IK_BUILD_TESTS "Build the GoogleTest suite" ${_marl_ik_default_tests})
option(MARL_IK_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(MARL_IK_BUILD_FUZZERS "Build the libFuzzer programs of tests/fuzz (clang only)" OFF)
if(SKBUILD)
  set(_marl_ik_default_install OFF)
else()
  set(_marl_ik_default_install ON)
endif()
option(MARL_IK_INSTALL "Install the C++ library, its headers and the CMake package marl_ik" ${_marl_ik_default_install})

include(cmake/Dependencies.cmake)
include(GNUInstallDirs)

# --- the core library: robot, tile coder, agents, reward, solver ---
set(MARL_IK_URDF "${CMAKE_CURRENT_SOURCE_DIR}/cpp/data/baxter_left_arm.urdf")
file(READ "${MARL_IK_URDF}" MARL_IK_BAXTER_URDF)
configure_file(cmake/baxter_urdf.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/baxter_urdf.cpp" @ONLY)

add_library(marl_ik_core STATIC
  cpp/src/robot.cpp
  cpp/src/pose.cpp
  cpp/src/models/kdl_chain.cpp
  cpp/src/models/urdf_loading.cpp
  cpp/src/models/continuum.cpp
  cpp/src/models/function.cpp
  cpp/src/models/xml_nesting.cpp
  cpp/src/tile_coder.cpp
  cpp/src/agent.cpp
  cpp/src/learner.cpp
  cpp/src/controller.cpp
  cpp/src/sensing.cpp
  cpp/src/noise_estimate.cpp
  cpp/src/solve_result.cpp
  cpp/src/task.cpp
  cpp/src/surrogate.cpp
  cpp/src/memory.cpp
  cpp/src/reaching.cpp
  cpp/src/model_ik.cpp
  cpp/src/perturbation.cpp
  cpp/src/config.cpp
  cpp/src/solver.cpp
  cpp/src/learning_stage.cpp
  cpp/src/precise.cpp
  cpp/src/sequence.cpp
  cpp/src/solver_io.cpp
  cpp/src/output_file.cpp
  cpp/src/json.cpp
  cpp/src/log.cpp
  cpp/src/robot_spec.cpp
  cpp/src/robot_state.cpp
  cpp/src/targets_file.cpp
  cpp/src/result_format.cpp
  cpp/src/reach_task.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/generated/baxter_urdf.cpp")
add_library(marl_ik::core ALIAS marl_ik_core)
set_target_properties(marl_ik_core PROPERTIES EXPORT_NAME core)
target_include_directories(marl_ik_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
target_link_libraries(marl_ik_core
  PUBLIC Eigen3::Eigen marl_ik::orocos_kdl
  PRIVATE marl_ik::kdl_parser urdfdom::urdfdom_model console_bridge::console_bridge)
target_compile_definitions(marl_ik_core PUBLIC MARL_IK_VERSION="${PROJECT_VERSION}")
target_compile_options(marl_ik_core PRIVATE -Wall -Wextra -Wpedantic)

# --- install: the library, its headers and the CMake package marl_ik (find_package(marl_ik CONFIG)
# gives marl_ik::core); the Python wheel (SKBUILD) installs only the module and the executable
if(MARL_IK_INSTALL)
  include(CMakePackageConfigHelpers)
  set(_marl_ik_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/marl_ik")
  install(TARGETS marl_ik_core EXPORT marl_ik_targets
          ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}")
  install(DIRECTORY cpp/include/marl_ik DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  install(EXPORT marl_ik_targets NAMESPACE marl_ik:: FILE marl_ikTargets.cmake DESTINATION "${_marl_ik_cmake_dir}")
  configure_package_config_file(cmake/marl_ikConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/marl_ikConfig.cmake"
                                INSTALL_DESTINATION "${_marl_ik_cmake_dir}")
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/marl_ikConfigVersion.cmake"
                                   COMPATIBILITY SameMinorVersion)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/marl_ikConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/marl_ikConfigVersion.cmake"
                cmake/marl_ikDependencies.cmake DESTINATION "${_marl_ik_cmake_dir}")
endif()

# The testable parts of the marl_ik executable (cli.hpp): the commands, the command
# line, the help and the output; the executable, test_cli and fuzz_cli compile them.
set(MARL_IK_CLI_SOURCES
  "${CMAKE_CURRENT_SOURCE_DIR}/cpp/apps/cli.cpp"
  "${CMAKE_CURRENT_SOURCE_DIR}/cpp/apps/cli_args.cpp"
  "${CMAKE_CURRENT_SOURCE_DIR}/cpp/apps/cli_help.cpp"
  "${CMAKE_CURRENT_SOURCE_DIR}/cpp/apps/cli_output.cpp")

if(MARL_IK_BUILD_APPS)
  add_executable(marl_ik cpp/apps/marl_ik.cpp ${MARL_IK_CLI_SOURCES})
  target_include_directories(marl_ik PRIVATE cpp/apps)
  target_link_libraries(marl_ik PRIVATE marl_ik::core)
  target_compile_options(marl_ik PRIVATE -Wall -Wextra)
  if(SKBUILD)
    install(TARGETS marl_ik DESTINATION "${SKBUILD_SCRIPTS_DIR}")
  else()
    install(TARGETS marl_ik DESTINATION bin)
  endif()
endif()

if(MARL_IK_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  python_add_library(_core MODULE WITH_SOABI
    python/src/module.cpp python/src/bind_robot.cpp python/src/bind_config.cpp python/src/bind_solver.cpp
    python/src/bind_io.cpp
    python/src/bind_envs.cpp python/src/bind_model_ik.cpp python/src/bind_pose.cpp python/src/bind_noise.cpp)
  target_link_libraries(_core PRIVATE marl_ik::core pybind11::headers)
  install(TARGETS _core DESTINATION marl_ik_cpp)
  install(FILES "${MARL_IK_URDF}" DESTINATION marl_ik_cpp/data)
endif()

if(MARL_IK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(examples)
  add_subdirectory(tests/cpp)
  if(MARL_IK_INSTALL)
    add_subdirectory(tests/install)
  endif()
endif()
if(MARL_IK_BUILD_TESTS OR MARL_IK_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(MARL_IK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
