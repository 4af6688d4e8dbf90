# Loop closing: the loops stage on a generated loop (determinism, resumability, bad input) and
# the vocabulary-tree benchmark (query + insert with 1,000 keyframes in the database).
vismap_add_test(loops_stage_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/loops_stage_test.cc
  DEPS vismap_stages TIMEOUT 120)

vismap_add_benchmark(loop_benchmark
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/loop_benchmark.cc
  DEPS vismap_loop)

# Online loop closing and map reuse in the track stage on tiny driven twice (issue 9 part 4).
vismap_add_test(map_reuse_integration_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/map_reuse_tiny_test.cc
  DEPS vismap_stages TIMEOUT 1800)

# Revisit queries on map reuse: a loop on lap 2 after the first one and on lap 3 of tiny driven
# three times, none false, no extra map points (issue 9 "loops found on every lap").
vismap_add_test(revisit_loops_integration_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/revisit_loops_tiny_test.cc
  DEPS vismap_stages TIMEOUT 1800)
