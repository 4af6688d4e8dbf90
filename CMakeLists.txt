cmake_minimum_required(VERSION 3.18)
project(vismap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VISMAP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VISMAP_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)
option(VISMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer build (clang only, `make fuzz`): everything instrumented for coverage + ASan + UBSan;
# the harnesses of tests/fuzz/ become fuzzers (tests/fuzz.cmake).
option(VISMAP_FUZZ "Build the libFuzzer harnesses of tests/fuzz with clang" OFF)

if(VISMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VISMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "vismap: VISMAP_FUZZ needs clang++ (Debian packages clang-14, libclang-rt-14-dev)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

include(cmake/Dependencies.cmake)
include(cmake/VismapTargets.cmake)

if(VISMAP_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# Layer order (dependencies point one way): app -> stages -> modules -> core.
add_subdirectory(pipeline/core)
add_subdirectory(evaluation)
add_subdirectory(datasets)
add_subdirectory(pipeline/features)
add_subdirectory(pipeline/frontend)
add_subdirectory(pipeline/fusion)
add_subdirectory(pipeline/loop)
add_subdirectory(pipeline/stages)
add_subdirectory(pipeline/study)
add_subdirectory(pipeline/app)
add_subdirectory(tests)
