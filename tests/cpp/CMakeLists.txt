# The GoogleTest suite: one executable per concept, each linked to the one core
# target. Test data paths reach the tests as compile definitions.
include(GoogleTest)

set(MARL_IK_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/tests/data")
# Optional: the shared reference folder. The tests that read it take it from the
# environment variable MARL_IK_SHARED at run time, else from this configure-time
# default (beside the clone), and skip themselves when it is absent.
set(MARL_IK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "Default of the optional shared reference folder (MARL_IK_SHARED overrides it at run time)")

foreach(_concept IN ITEMS robot tile_coder agent solver solver_file config controller surrogate continuum io reach_task
                         model_ik perturbation pose task sensing noise_estimate)
  set(_target test_${_concept})
  add_executable(${_target} test_${_concept}.cpp)
  target_link_libraries(${_target} PRIVATE marl_ik::core GTest::gtest_main)
  target_compile_definitions(${_target} PRIVATE
    MARL_IK_TEST_DATA_DIR="${MARL_IK_TEST_DATA_DIR}"
    MARL_IK_SHARED_DIR="${MARL_IK_SHARED_DIR}")
  target_compile_options(${_target} PRIVATE -Wall -Wextra)
  gtest_discover_tests(${_target} DISCOVERY_TIMEOUT 30)
endforeach()

# test_robot checks the URDF nesting scan (cpp/src/models/xml_nesting.hpp) against
# TinyXML itself, urdfdom's XML parser (libtinyxml-dev comes with liburdfdom-dev).
find_library(MARL_IK_TINYXML tinyxml REQUIRED)
target_link_libraries(test_robot PRIVATE ${MARL_IK_TINYXML})
target_include_directories(test_robot PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src ${PROJECT_SOURCE_DIR}/tests/fuzz)
target_include_directories(test_controller PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)  # reaching.hpp

# The marl_ik command line: its parsing functions, then the binary end to end.
if(TARGET marl_ik)
  add_executable(test_cli test_cli.cpp ${MARL_IK_CLI_SOURCES})
  target_include_directories(test_cli PRIVATE ${PROJECT_SOURCE_DIR}/cpp/apps)
  target_link_libraries(test_cli PRIVATE marl_ik::core GTest::gtest_main)
  target_compile_definitions(test_cli PRIVATE MARL_IK_TEST_DATA_DIR="${MARL_IK_TEST_DATA_DIR}")
  target_compile_options(test_cli PRIVATE -Wall -Wextra)
  gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 30)

  # ctest checks "non-zero" (WILL_FAIL) but not "exactly 2", so a small script
  # checks both the exit code and the output.
  set(MARL_IK_CLI_CHECK "${CMAKE_CURRENT_BINARY_DIR}/marl_ik_cli_check.cmake")
  file(WRITE "${MARL_IK_CLI_CHECK}" [=[
execute_process(COMMAND "${EXE}" ${ARGS} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code STREQUAL CODE)
  message(FATAL_ERROR "exit code ${code}, expected ${CODE}\nstdout: ${out}\nstderr: ${err}")
endif()
if(NOT "${out}${err}" MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}'\nstdout: ${out}\nstderr: ${err}")
endif()
]=])
  # marl_ik_cli_test(NAME CODE REGEX ARGS...): `marl_ik ARGS` exits with CODE and prints REGEX.
  function(marl_ik_cli_test name code regex)
    add_test(NAME ${name}
             COMMAND ${CMAKE_COMMAND} "-DEXE=$<TARGET_FILE:marl_ik>" "-DCODE=${code}"
                     "-DREGEX=${regex}" "-DARGS=${ARGN}" -P "${MARL_IK_CLI_CHECK}"
             WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  endfunction()

  set(_targets "${CMAKE_CURRENT_BINARY_DIR}/cli_targets.csv")
  file(WRITE "${_targets}" "# five planar targets\nid,x,y\na,0.5,0.3\nb,-0.4,0.6\n\nc,0.0,-0.8\nd,0.7,0.1\ne,0.2,0.2\n")
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/cli_bad_targets.csv" "x,y\n0.5,0.3\n0.4,abc\n")
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/cli_planar_z.csv" "x,y,z\n0.5,0.3,0\n0.4,0.2,0.1\n")

  marl_ik_cli_test(cli_version 0 "^marl_ik ${PROJECT_VERSION}" --version)
  marl_ik_cli_test(cli_help 0 "Usage:" --help)
  marl_ik_cli_test(cli_solve_help 0 "--json" solve --help)
  marl_ik_cli_test(cli_solve_planar 0 "status: +converged" solve --robot planar --target 0.5 0.3)
  marl_ik_cli_test(cli_solve_planar_json 0 "^{\"robot\":\"planar-6\",\"seed\":1,\"status\":.*\"config\":{.*}}"
                   solve --robot planar --target 0.5 0.3 --seed 1 --json)
  marl_ik_cli_test(cli_solve_baxter 0 "robot: +baxter_left_arm"
                   solve --robot baxter --target 0.6 0.5 0.2 --episodes 20)
  marl_ik_cli_test(cli_sweep_planar 0 "of 5 targets"
                   sweep --robot planar --targets "${_targets}" --out cli_sweep_out.csv --threads 2)
  marl_ik_cli_test(cli_error_no_command 2 "marl_ik: error: no command")
  marl_ik_cli_test(cli_error_bad_number 2 "--alpha 1.5x: alpha must be a number, got '1.5x'"
                   solve --robot planar --target 0.5 0.3 --alpha 1.5x)
  marl_ik_cli_test(cli_error_unknown_flag 2 "unknown flag '--frobnicate'"
                   solve --robot planar --target 0.5 0.3 --frobnicate)
  marl_ik_cli_test(cli_error_config_range 2 "alpha must be in"
                   solve --robot planar --target 0.5 0.3 --alpha 1.5)
  marl_ik_cli_test(cli_error_target_size 2 "target must have size 3"
                   solve --robot baxter --target 0.5 0.3)
  marl_ik_cli_test(cli_error_missing_urdf 2 "URDF file not found"
                   solve --robot missing.urdf --base base --tip tip --target 1 2 3)
  marl_ik_cli_test(cli_error_urdf_needs_base 2 "needs base_link and tip_link"
                   solve --robot "${MARL_IK_TEST_DATA_DIR}/spin_slide.urdf" --tip tip --target 1 2 3)
  marl_ik_cli_test(cli_error_csv_line 2 "cli_bad_targets.csv:3: column 'y'"
                   sweep --robot planar --targets cli_bad_targets.csv --out cli_never.csv)
  marl_ik_cli_test(cli_sweep_set_and_out_dev_null 0 "reached [0-9]+ of 5 targets.*wrote /dev/null"
                   sweep --robot planar:6:1.0 --set r_min=1.5 --set r_max=2 --targets "${_targets}" --out /dev/null
                   --episodes 2)
  marl_ik_cli_test(cli_error_out_is_targets 2 "is the same file as --targets"
                   sweep --robot planar --targets "${_targets}" --out "${_targets}")
  marl_ik_cli_test(cli_error_csv_planar_z 2 "cli_planar_z.csv:3: target\\[2\\] must be 0 for a planar arm"
                   sweep --robot planar --targets cli_planar_z.csv --out cli_never.csv)
  # The URDFs of issue 9 that crashed marl_ik (exit 139); tests/fuzz writes them at configure time.
  set(_big "${PROJECT_BINARY_DIR}/tests/fuzz/generated/urdf")
  marl_ik_cli_test(cli_error_deep_urdf 2 "deep_nesting_50000.urdf' nests its XML elements more than 1024 deep"
                   solve --robot "${_big}/deep_nesting_50000.urdf" --base base --tip tip --target 0.1 0.1 0.1)
  marl_ik_cli_test(cli_error_long_urdf 2 "long_chain_10000.urdf' is more than 1024 links deep"
                   solve --robot "${_big}/long_chain_10000.urdf" --base l0 --tip l9999 --target 0.1 0.1 0.1)
endif()

# The numbered examples run as smoke tests: example 1 exits 0 only if it reaches its target.
foreach(_example IN ITEMS 01_solve_planar 02_solve_many_baxter 03_continuum_arm)
  add_test(NAME example_${_example} COMMAND example_${_example})
endforeach()
set_tests_properties(example_01_solve_planar PROPERTIES PASS_REGULAR_EXPRESSION "status converged")
