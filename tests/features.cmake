# Feature layer: integration tests on real data (Oxford affine sets, KITTI slice), the
# features stage, and benchmarks.
file(GLOB VISMAP_FEATURES_INTEGRATION CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/features_*.cc)
if(VISMAP_FEATURES_INTEGRATION)
  set(VISMAP_FEATURES_INTEGRATION_DEPS vismap_features vismap_features_testing)
  if(TARGET vismap_stages)
    list(APPEND VISMAP_FEATURES_INTEGRATION_DEPS vismap_stages)
  endif()
  # The synthetic stereo pairs are rendered through the datasets module's renderer.
  list(APPEND VISMAP_FEATURES_INTEGRATION_DEPS vismap_datasets)
  vismap_add_test(features_integration_test SOURCES ${VISMAP_FEATURES_INTEGRATION}
    DEPS ${VISMAP_FEATURES_INTEGRATION_DEPS} TIMEOUT 180)
endif()
vismap_add_benchmark(bench_features SOURCES bench_features.cc DEPS vismap_features vismap_features_testing)
