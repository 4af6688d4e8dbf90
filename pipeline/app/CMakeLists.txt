# The vismap executable: every cmd_*.cc here registers one subcommand.
file(GLOB VISMAP_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(vismap ${VISMAP_APP_SOURCES})
target_include_directories(vismap PRIVATE ${PROJECT_SOURCE_DIR})
foreach(lib vismap_study vismap_stages vismap_frontend vismap_features vismap_datasets vismap_evaluation vismap_core)
  if(TARGET ${lib})
    target_link_libraries(vismap PRIVATE ${lib})
  endif()
endforeach()
target_link_libraries(vismap PRIVATE CLI11::CLI11)
# `make` leaves the executable at build/vismap.
set_target_properties(vismap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# `vismap study report` calls the repository's scripts/report.py.
target_compile_definitions(vismap PRIVATE VISMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
