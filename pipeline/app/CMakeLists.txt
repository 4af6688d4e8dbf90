file(GLOB VISMAP_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(vismap ${VISMAP_APP_SOURCES})
target_include_directories(vismap PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vismap PRIVATE vismap_evaluation vismap_core CLI11::CLI11)
# `make` leaves the executable at build/vismap.
set_target_properties(vismap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
