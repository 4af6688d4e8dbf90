# Every external dependency, found once; a missing one fails with the Debian package to
# install (`make deps` installs them all).
include(FindPkgConfig)

macro(vismap_require found_var what debian_package)
  if(NOT ${found_var})
    message(FATAL_ERROR
      "vismap: ${what} was not found. Install the Debian package '${debian_package}' "
      "(or run `make deps`).")
  endif()
endmacro()

find_package(Eigen3 3.3 QUIET NO_MODULE)
vismap_require(Eigen3_FOUND "Eigen3" "libeigen3-dev")

find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs features2d calib3d)
vismap_require(OpenCV_FOUND "OpenCV (core, imgproc, imgcodecs, features2d, calib3d)" "libopencv-dev")

find_package(Ceres QUIET)
vismap_require(Ceres_FOUND "Ceres Solver" "libceres-dev")
find_path(VISMAP_CHOLMOD_INCLUDE cholmod.h PATH_SUFFIXES suitesparse)
vismap_require(VISMAP_CHOLMOD_INCLUDE "SuiteSparse (CHOLMOD)" "libsuitesparse-dev")

pkg_check_modules(FLANN QUIET IMPORTED_TARGET flann)
vismap_require(FLANN_FOUND "FLANN" "libflann-dev")

find_package(GeographicLib QUIET)
if(NOT GeographicLib_FOUND)
  find_path(GeographicLib_INCLUDE_DIRS GeographicLib/LocalCartesian.hpp)
  find_library(GeographicLib_LIBRARIES NAMES Geographic GeographicLib)
  if(GeographicLib_INCLUDE_DIRS AND GeographicLib_LIBRARIES)
    set(GeographicLib_FOUND TRUE)
  endif()
endif()
vismap_require(GeographicLib_FOUND "GeographicLib" "libgeographiclib-dev")
if(NOT TARGET vismap_geographiclib)
  add_library(vismap_geographiclib INTERFACE)
  target_include_directories(vismap_geographiclib INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(vismap_geographiclib INTERFACE ${GeographicLib_LIBRARIES})
endif()

find_package(nlohmann_json 3 QUIET)
vismap_require(nlohmann_json_FOUND "nlohmann-json" "nlohmann-json3-dev")

find_package(CLI11 QUIET)
vismap_require(CLI11_FOUND "CLI11" "libcli11-dev")

pkg_check_modules(DEFLATE QUIET IMPORTED_TARGET libdeflate)
vismap_require(DEFLATE_FOUND "libdeflate" "libdeflate-dev")

find_package(BZip2 QUIET)
vismap_require(BZIP2_FOUND "libbz2" "libbz2-dev")

find_package(Threads REQUIRED)

if(VISMAP_BUILD_TESTS)
  find_package(GTest QUIET)
  vismap_require(GTest_FOUND "GoogleTest" "libgtest-dev")
endif()
if(VISMAP_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  vismap_require(benchmark_FOUND "Google Benchmark" "libbenchmark-dev")
endif()
