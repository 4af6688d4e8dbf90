# Odometry fusion (thesis §5.5): odometry in the left-camera frame, prediction, the fallback,
# synthetic map points and odometry factors. Sources are globbed; *_test.cc form fusion_test.
file(GLOB VISMAP_FUSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
set(VISMAP_FUSION_TESTS ${VISMAP_FUSION_SOURCES})
list(FILTER VISMAP_FUSION_SOURCES EXCLUDE REGEX "_(test|bench)\\.cc$")
list(FILTER VISMAP_FUSION_TESTS INCLUDE REGEX "_test\\.cc$")
if(VISMAP_FUSION_SOURCES)
  vismap_add_library(vismap_fusion SOURCES ${VISMAP_FUSION_SOURCES} DEPS vismap_frontend vismap_datasets vismap_core)
  if(VISMAP_FUSION_TESTS)
    vismap_add_test(fusion_test SOURCES ${VISMAP_FUSION_TESTS} DEPS vismap_fusion TIMEOUT 120)
  endif()
endif()
