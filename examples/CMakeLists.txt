# Numbered C++ examples; tests/cpp runs each one as a smoke test.
foreach(_example IN ITEMS 01_solve_planar 02_solve_many_baxter 03_continuum_arm)
  add_executable(example_${_example} ${_example}.cpp)
  target_link_libraries(example_${_example} PRIVATE marl_ik::core)
endforeach()
