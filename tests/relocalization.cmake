# Relocalization in the tracker on the tiny synthetic preset (30 black frames crossed in the
# same gauge; without relocalization a new gauge) and the `vismap localize` command line.
vismap_add_test(relocalization_integration_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/relocalization_tiny_test.cc
  DEPS vismap_stages TIMEOUT 300)
vismap_add_test(localize_cli_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/localize_cli_test.cc
  DEPS vismap_stages TIMEOUT 300)
add_dependencies(localize_cli_test vismap)
