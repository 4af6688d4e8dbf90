# Feature layer: our own SURF, Harris/FAST corners with patches and ZMSSD, descriptor
# matching (FLANN + brute force) and stereo matching. Sources are listed, tests sit beside them.
file(GLOB VISMAP_FEATURES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER VISMAP_FEATURES_SOURCES EXCLUDE REGEX "_test\\.cc$")
vismap_add_library(vismap_features SOURCES ${VISMAP_FEATURES_SOURCES}
  DEPS vismap_core ${OpenCV_LIBS} PkgConfig::FLANN)

file(GLOB VISMAP_FEATURES_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
vismap_add_test(features_test SOURCES ${VISMAP_FEATURES_TESTS} DEPS vismap_features TIMEOUT 120)
