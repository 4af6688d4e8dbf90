# Integration tests of the front-end: the KITTI slice end to end (track -> eval), determinism,
# robustness to dropped, black and out-of-order frames, and the tiny synthetic preset end to end.
vismap_add_test(frontend_integration_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/frontend_kitti_test.cc ${CMAKE_CURRENT_LIST_DIR}/frontend_robustness_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/frontend_synth_test.cc
  DEPS vismap_stages TIMEOUT 300)

# Corners described by the tracker (same bytes as stored descriptors) and surf_ptam_fast (issue 12).
vismap_add_test(frontend_fast_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/frontend_fast_test.cc
  DEPS vismap_stages TIMEOUT 300)

# Local BA beside the tracker (track.local_ba.defer_frames, issue 12): bytes independent of its speed.
vismap_add_test(frontend_deferred_ba_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/frontend_deferred_ba_test.cc
  DEPS vismap_stages TIMEOUT 300)

vismap_add_benchmark(frontend_benchmark
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/frontend_benchmark.cc
  DEPS vismap_stages)

vismap_add_test(frontend_variants_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/frontend_variants_test.cc
  DEPS vismap_stages TIMEOUT 60)

# PTAM's coarse stage by patches on an in-memory rendered 1 m jump (seconds).
vismap_add_test(frontend_coarse_search_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/frontend_coarse_search_test.cc
  DEPS vismap_stages TIMEOUT 120)

# `vismap run` with features ahead of tracking vs sequential: same bytes; --max-frames.
vismap_add_test(run_pipelined_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/run_pipelined_test.cc
  DEPS vismap_stages TIMEOUT 300)
