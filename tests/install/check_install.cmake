# cmake -DBUILD_DIR=... -DWORK_DIR=... -DCONSUMER_DIR=... -DEXAMPLE=... -DGENERATOR=... -DCXX=...
#       -DBUILD_TYPE=... -DCXX_FLAGS=... -DCXX_FLAGS_CONFIG=... -DLINKER_FLAGS=... -P check_install.cmake
# Installs BUILD_DIR into WORK_DIR/prefix, builds CONSUMER_DIR (the example) against it with the
# same compiler, build type and flags, runs it.
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "${what} failed (exit ${code}):\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
string(TOUPPER "${BUILD_TYPE}" config)
set(prefix "${WORK_DIR}/prefix")
run("cmake --install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f include/marl_ik/solver.hpp include/marl_ik/models/kdl_chain.hpp)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "${f} was not installed into ${prefix}")
  endif()
endforeach()
run("configuring the outside project" "${CMAKE_COMMAND}" -S "${CONSUMER_DIR}" -B "${WORK_DIR}/build"
    -G "${GENERATOR}" "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_PREFIX_PATH=${prefix}"
    "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}" "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_CXX_FLAGS_${config}=${CXX_FLAGS_CONFIG}"
    "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}"
    "-DEXPECTED_PREFIX=${prefix}" "-DEXAMPLE=${EXAMPLE}")
run("building the outside project" "${CMAKE_COMMAND}" --build "${WORK_DIR}/build")
run("running the example built against the installed package" "${WORK_DIR}/build/solve_planar")
if(NOT run_output MATCHES "status converged")
  message(FATAL_ERROR "the example did not converge:\n${run_output}")
endif()
message("${run_output}")
