# Benchmarks, outside the test suite. Built with -DMARL_IK_BUILD_BENCH=ON:
#   marl_ik_micro  Google Benchmark micro-benchmarks (FK, tile coding, learning step, solves, threads)
#   marl_ik_kdl_ik KDL's model-based IK solvers (LMA, NR_JL) on a target CSV, for compare.py
# Both link the one core target.

add_executable(marl_ik_micro micro.cpp)
target_link_libraries(marl_ik_micro PRIVATE marl_ik::core benchmark::benchmark)
target_compile_options(marl_ik_micro PRIVATE -Wall -Wextra)

add_executable(marl_ik_kdl_ik kdl_ik.cpp)
target_link_libraries(marl_ik_kdl_ik PRIVATE marl_ik::core)
target_compile_options(marl_ik_kdl_ik PRIVATE -Wall -Wextra)
