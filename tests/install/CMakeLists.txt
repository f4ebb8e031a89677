# The installed package as an outside project uses it: `cmake --install` of this
# build into a prefix under the build tree, then examples/01_solve_planar.cpp built
# against it with find_package(marl_ik CONFIG) (consumer/) and run.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _marl_ik_config)
add_test(NAME install_and_build_against_the_package
         COMMAND ${CMAKE_COMMAND}
                 "-DBUILD_DIR=${PROJECT_BINARY_DIR}"
                 "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work"
                 "-DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer"
                 "-DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/01_solve_planar.cpp"
                 "-DGENERATOR=${CMAKE_GENERATOR}"
                 "-DCXX=${CMAKE_CXX_COMPILER}"
                 # the outside project builds as this one does (a sanitized library needs sanitized users)
                 "-DBUILD_TYPE=${CMAKE_BUILD_TYPE}"
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 "-DCXX_FLAGS_CONFIG=${CMAKE_CXX_FLAGS_${_marl_ik_config}}"
                 "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake")
# it installs the whole build: run it after the other tests' targets are built, on its own
set_tests_properties(install_and_build_against_the_package PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
