# Feature layer: our own SURF, Harris/FAST corners with patches and ZMSSD, descriptor
# matching (FLANN + brute force) and stereo matching. Sources are listed, tests sit beside them.
file(GLOB VISMAP_FEATURES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER VISMAP_FEATURES_SOURCES EXCLUDE REGEX "(_test|test_images)\\.cc$")
vismap_add_library(vismap_features SOURCES ${VISMAP_FEATURES_SOURCES}
  DEPS vismap_core ${OpenCV_LIBS} PkgConfig::FLANN)

# Synthetic test images shared by unit tests, integration tests and benchmarks.
vismap_add_library(vismap_features_testing SOURCES test_images.cc DEPS ${OpenCV_LIBS})

file(GLOB VISMAP_FEATURES_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
vismap_add_test(features_test SOURCES ${VISMAP_FEATURES_TESTS}
  DEPS vismap_features vismap_features_testing TIMEOUT 120)
