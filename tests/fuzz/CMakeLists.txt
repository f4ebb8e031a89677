# Fuzz targets (docs/reliability.md): URDF loading (fuzz_urdf.cpp), the marl_ik
# command line's argument parsing, robot specs and target files (fuzz_cli.cpp), and
# the solver-file loader (fuzz_solver.cpp).
# Each defines LLVMFuzzerTestOneInput and is built in one or both ways:
#
#  MARL_IK_BUILD_TESTS    fuzz_replay_urdf, fuzz_replay_cli, fuzz_replay_solver: the entry point
#                         linked with replay_main.cpp into a plain program (any
#                         compiler, no libFuzzer). One ctest each replays every
#                         file of corpus/<entry>/, regressions/<entry>/ and the
#                         generated big URDFs in <build>/tests/fuzz/generated/urdf/.
#  MARL_IK_BUILD_FUZZERS  fuzz_urdf, fuzz_cli, fuzz_solver: libFuzzer programs; clang only.
#                         .ci/fuzz.sh configures build/fuzz with clang++ and
#                         -fsanitize=fuzzer-no-link,address,undefined in
#                         CMAKE_CXX_FLAGS, so that the core is instrumented too.

set(MARL_IK_FUZZ_DIR "${CMAKE_CURRENT_LIST_DIR}")
set(_marl_ik_apps_dir "${PROJECT_SOURCE_DIR}/cpp/apps")
set(_marl_ik_fuzz_urdf_sources "${MARL_IK_FUZZ_DIR}/fuzz_urdf.cpp")
set(_marl_ik_fuzz_cli_sources "${MARL_IK_FUZZ_DIR}/fuzz_cli.cpp" ${MARL_IK_CLI_SOURCES})
set(_marl_ik_fuzz_solver_sources "${MARL_IK_FUZZ_DIR}/fuzz_solver.cpp")

# Links the core and puts the program in <build>/tests/fuzz/, where the
# scripts and docs/reliability.md expect it.
function(_marl_ik_fuzz_link target)
  target_link_libraries(${target} PRIVATE marl_ik::core)
  target_include_directories(${target} PRIVATE "${_marl_ik_apps_dir}")
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests/fuzz")
endfunction()

# fuzz_urdf.cpp checks the core's URDF nesting scan (cpp/src/models/xml_nesting.hpp)
# against TinyXML itself (libtinyxml-dev comes with liburdfdom-dev).
find_library(MARL_IK_TINYXML tinyxml REQUIRED)
function(_marl_ik_fuzz_link_urdf target)
  target_link_libraries(${target} PRIVATE ${MARL_IK_TINYXML})
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/cpp/src")
endfunction()

# The big seeds of issue 9 are written at configure time (big_urdfs.cmake), not committed.
include("${MARL_IK_FUZZ_DIR}/big_urdfs.cmake")
set(MARL_IK_FUZZ_GENERATED_DIR "${PROJECT_BINARY_DIR}/tests/fuzz/generated")
file(MAKE_DIRECTORY "${MARL_IK_FUZZ_GENERATED_DIR}/urdf")
marl_ik_write_big_urdfs("${MARL_IK_FUZZ_GENERATED_DIR}/urdf")
set(_marl_ik_fuzz_urdf_generated "${MARL_IK_FUZZ_GENERATED_DIR}/urdf")
set(_marl_ik_fuzz_cli_generated "")
set(_marl_ik_fuzz_solver_generated "")

if(MARL_IK_BUILD_TESTS)
  foreach(_entry IN ITEMS urdf cli solver)
    set(_target fuzz_replay_${_entry})
    add_executable(${_target} "${MARL_IK_FUZZ_DIR}/replay_main.cpp" ${_marl_ik_fuzz_${_entry}_sources})
    _marl_ik_fuzz_link(${_target})
    add_test(NAME ${_target}
             COMMAND ${_target} "${MARL_IK_FUZZ_DIR}/corpus/${_entry}"
                     "${MARL_IK_FUZZ_DIR}/regressions/${_entry}" ${_marl_ik_fuzz_${_entry}_generated})
    # A hang is a finding: the whole replay takes about a second (most of it the 10,000-link chain).
    set_tests_properties(${_target} PROPERTIES TIMEOUT 120)
  endforeach()
  _marl_ik_fuzz_link_urdf(fuzz_replay_urdf)
  # Leaks inside urdfdom on looped URDFs (lsan.supp says why); no effect without ASan.
  set_tests_properties(fuzz_replay_urdf PROPERTIES
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${MARL_IK_FUZZ_DIR}/lsan.supp:print_suppressions=1")
endif()

if(MARL_IK_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MARL_IK_BUILD_FUZZERS needs clang for libFuzzer; "
                        "configure with -DCMAKE_CXX_COMPILER=clang++ (see .ci/fuzz.sh)")
  endif()
  foreach(_entry IN ITEMS urdf cli solver)
    add_executable(fuzz_${_entry} ${_marl_ik_fuzz_${_entry}_sources})
    _marl_ik_fuzz_link(fuzz_${_entry})
    target_compile_options(fuzz_${_entry} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${_entry} PRIVATE -fsanitize=fuzzer)
  endforeach()
  _marl_ik_fuzz_link_urdf(fuzz_urdf)
endif()
