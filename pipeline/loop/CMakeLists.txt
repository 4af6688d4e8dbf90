# Loop closing (thesis §4.3, §5.4): vocabulary tree, loop detection and verification,
# duplicate merging, pose graph and full-loop BA. Knows nothing about files beyond its own
# artifact formats; pipeline/stages does the stage I/O. Sources are globbed so the parts can
# be added file by file; *_test.cc files form loop_test.
file(GLOB VISMAP_LOOP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
set(VISMAP_LOOP_TESTS ${VISMAP_LOOP_SOURCES})
list(FILTER VISMAP_LOOP_SOURCES EXCLUDE REGEX "_(test|bench)\\.cc$")
list(FILTER VISMAP_LOOP_TESTS INCLUDE REGEX "_test\\.cc$")
if(VISMAP_LOOP_SOURCES)
  vismap_add_library(vismap_loop SOURCES ${VISMAP_LOOP_SOURCES} DEPS vismap_frontend vismap_features vismap_core)
  if(VISMAP_LOOP_TESTS)
    vismap_add_test(loop_test SOURCES ${VISMAP_LOOP_TESTS} DEPS vismap_loop TIMEOUT 120)
  endif()
endif()
