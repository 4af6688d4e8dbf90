# Dataset readers (KITTI odometry, the Rawseeds layout) and the synthetic stereo world.
find_package(PNG REQUIRED)  # quiet PNG decoding (datasets/image_file.h); libdeflate: grey_png.h
file(GLOB VISMAP_SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/synth/*.cc)
list(FILTER VISMAP_SYNTH_SOURCES EXCLUDE REGEX "_test\\.cc$|_bench\\.cc$")
vismap_add_library(vismap_datasets
  SOURCES dataset.cc descriptor.cc image_file.cc grey_png.cc kitti_reader.cc rawseeds_reader.cc ${VISMAP_SYNTH_SOURCES}
  DEPS vismap_core ${OpenCV_LIBS} PNG::PNG PkgConfig::DEFLATE)
target_include_directories(vismap_datasets PUBLIC ${OpenCV_INCLUDE_DIRS})

vismap_add_benchmark(datasets_synth_bench SOURCES synth/synth_bench.cc DEPS vismap_datasets Threads::Threads)
