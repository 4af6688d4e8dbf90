# Helpers so that every module's CMakeLists.txt stays a few lines long.

# vismap_add_library(NAME SOURCES ... DEPS ...): one static library per module; includes
# are written from the repository root ("pipeline/core/camera.h").
function(vismap_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

# vismap_add_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with ctest.
# Tests find the real data through VISMAP_DATA (tests/test_data.h).
function(vismap_add_test name)
  if(NOT VISMAP_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    VISMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    VISMAP_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} DISCOVERY_TIMEOUT 60)
endfunction()

# vismap_add_benchmark(NAME SOURCES ... DEPS ...): a Google Benchmark executable, run by `make bench`.
function(vismap_add_benchmark name)
  if(NOT VISMAP_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE VISMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_property(GLOBAL APPEND PROPERTY VISMAP_BENCHMARKS ${name})
endfunction()
