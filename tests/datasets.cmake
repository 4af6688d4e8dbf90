# Integration tests of the dataset readers and the synthetic generator.
file(GLOB VISMAP_DATASETS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/datasets_*.cc)
if(VISMAP_DATASETS_TESTS)
  vismap_add_test(datasets_test SOURCES ${VISMAP_DATASETS_TESTS} DEPS vismap_datasets TIMEOUT 120)
endif()
vismap_add_benchmark(bench_image_decode SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_image_decode.cc
  DEPS vismap_datasets vismap_features_testing)
