# Integration tests of the odometry fusion on the tiny synthetic preset: a stretch of black
# frames crossed on odometry, datasets without odometry unchanged, bad odometry input.
vismap_add_test(fusion_integration_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/fusion_tiny_test.cc
  DEPS vismap_stages TIMEOUT 300)
