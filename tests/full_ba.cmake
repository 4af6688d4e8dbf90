# Loop correction (the `ba` stage): the stage end to end on generated and tiny runs, and the
# thesis-size full-BA benchmark.
vismap_add_benchmark(full_ba_benchmark
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/full_ba_benchmark.cc
  DEPS vismap_loop)

vismap_add_test(full_ba_stage_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/full_ba_stage_test.cc
  DEPS vismap_stages TIMEOUT 120)
