# Loop closing: the loops stage on a generated loop (determinism, resumability, bad input) and
# the vocabulary-tree benchmark (query + insert with 1,000 keyframes in the database).
vismap_add_test(loops_stage_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/loops_stage_test.cc
  DEPS vismap_stages TIMEOUT 120)

vismap_add_benchmark(loop_benchmark
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/loop_benchmark.cc
  DEPS vismap_loop)
