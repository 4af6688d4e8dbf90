# Integration tests (real data through VISMAP_DATA, generated data) and benchmarks.
# Unit tests live beside the code they test.
file(GLOB VISMAP_INTEGRATION_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${VISMAP_INTEGRATION_CMAKE})
  include(${f})
endforeach()

get_property(VISMAP_ALL_BENCHMARKS GLOBAL PROPERTY VISMAP_BENCHMARKS)
set(VISMAP_BENCH_COMMANDS COMMAND ${CMAKE_COMMAND} -E echo "vismap benchmarks")
foreach(b ${VISMAP_ALL_BENCHMARKS})
  list(APPEND VISMAP_BENCH_COMMANDS COMMAND $<TARGET_FILE:${b}> --benchmark_counters_tabular=true)
endforeach()
add_custom_target(bench ${VISMAP_BENCH_COMMANDS} DEPENDS ${VISMAP_ALL_BENCHMARKS} vismap
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR} USES_TERMINAL)
