file(GLOB VISMAP_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER VISMAP_EVAL_SOURCES EXCLUDE REGEX "_(test|bench)\\.cc$")
vismap_add_library(vismap_evaluation SOURCES ${VISMAP_EVAL_SOURCES}
  DEPS vismap_core vismap_geographiclib)

vismap_add_test(evaluation_test
  SOURCES alignment_test.cc association_test.cc metrics_test.cc plane_fit_test.cc trajectory_io_test.cc
  DEPS vismap_evaluation)
vismap_add_benchmark(evaluation_bench SOURCES evaluate_bench.cc DEPS vismap_evaluation)
