// Decoding one 640x480 8-bit grey PNG (the textured benchmark image, encoded by OpenCV with
// its default filters and compression), single thread (`make bench`): libpng's simplified API
// (what ReadGreyImageFile used for every PNG) against datasets/grey_png.h (libdeflate + our
// row unfiltering), the same pixels.
#include <benchmark/benchmark.h>
#include <png.h>

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "datasets/grey_png.h"
#include "pipeline/features/test_images.h"

namespace {

const std::string& EncodedFrame() {
  static const std::string bytes = [] {
    std::vector<uchar> png;
    cv::imencode(".png", vismap::features::TexturedTestImage(640, 480, 42), png);
    return std::string(png.begin(), png.end());
  }();
  return bytes;
}

void BM_GreyPngLibpng(benchmark::State& state) {
  const std::string& bytes = EncodedFrame();
  cv::Mat out(480, 640, CV_8UC1);
  for (auto _ : state) {
    png_image image;
    std::memset(&image, 0, sizeof(image));
    image.version = PNG_IMAGE_VERSION;
    png_image_begin_read_from_memory(&image, bytes.data(), bytes.size());
    image.format = PNG_FORMAT_GRAY;
    png_image_finish_read(&image, nullptr, out.data, static_cast<png_int_32>(out.step[0]), nullptr);
    png_image_free(&image);
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["bytes"] = static_cast<double>(bytes.size());
}
BENCHMARK(BM_GreyPngLibpng)->Unit(benchmark::kMillisecond);

void BM_GreyPngFast(benchmark::State& state) {
  const std::string& bytes = EncodedFrame();
  cv::Mat out;
  for (auto _ : state) {
    if (!vismap::datasets::DecodeSimpleGreyPng(bytes, &out)) state.SkipWithError("not decoded");
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["bytes"] = static_cast<double>(bytes.size());
}
BENCHMARK(BM_GreyPngFast)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
