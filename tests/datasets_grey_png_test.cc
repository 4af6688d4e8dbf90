// The fast grey PNG decoder (datasets/grey_png.h) against libpng's simplified API, the decoder
// it stands in for: every filter type, odd sizes, the datasets' own files; and false (libpng
// decides) for every layout or defect it does not take.
#include <gtest/gtest.h>
#include <libdeflate.h>
#include <png.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "datasets/grey_png.h"
#include "pipeline/core/artifact.h"
#include "tests/test_data.h"

namespace vismap::datasets {
namespace {

void Append(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), n);
}
void Flush(png_structp) {}

// Encodes `image` (CV_8UC1) with the given libpng filter mask, bit depth 8 (or 16: each pixel
// doubled), interlace, and an optional gAMA chunk.
std::string Encode(const cv::Mat& image, int filters, int bit_depth = 8, bool interlaced = false,
                   bool gamma = false) {
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng could not encode the test image";
    return "";
  }
  png_set_write_fn(png, &out, Append, Flush);
  png_set_IHDR(png, info, image.cols, image.rows, bit_depth, PNG_COLOR_TYPE_GRAY,
               interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, filters);
  if (gamma) png_set_gAMA(png, info, 1.0);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);
  const int passes = interlaced ? png_set_interlace_handling(png) : 1;
  std::vector<uint16_t> wide(image.cols);
  for (int pass = 0; pass < passes; ++pass)
    for (int y = 0; y < image.rows; ++y) {
      if (bit_depth == 16) {
        for (int x = 0; x < image.cols; ++x) wide[x] = static_cast<uint16_t>(image.at<uint8_t>(y, x) * 257);
        png_write_row(png, reinterpret_cast<png_const_bytep>(wide.data()));
      } else {
        png_write_row(png, image.ptr<uint8_t>(y));
      }
    }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

// libpng's simplified API to 8-bit grey: what ReadGreyImageFile did for every PNG before.
cv::Mat LibpngGrey(const std::string& bytes) {
  png_image image;
  std::memset(&image, 0, sizeof(image));
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) return cv::Mat();
  image.format = PNG_FORMAT_GRAY;
  cv::Mat out(static_cast<int>(image.height), static_cast<int>(image.width), CV_8UC1);
  const bool ok =
      png_image_finish_read(&image, nullptr, out.data, static_cast<png_int_32>(out.step[0]), nullptr);
  png_image_free(&image);
  return ok ? out : cv::Mat();
}

// Smooth ramps (the predictors matter), noise (every byte value) and flat runs.
cv::Mat TestImage(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat image(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const int region = (x / 16 + y / 16) % 3;
      image.at<uint8_t>(y, x) = static_cast<uint8_t>(region == 0   ? (3 * x + 5 * y) & 255
                                                     : region == 1 ? rng() & 255
                                                                   : 200);
    }
  return image;
}

void ExpectSamePixels(const std::string& bytes, const std::string& what) {
  const cv::Mat expected = LibpngGrey(bytes);
  ASSERT_FALSE(expected.empty()) << what;
  cv::Mat got;
  ASSERT_TRUE(DecodeSimpleGreyPng(bytes, &got)) << what;
  ASSERT_EQ(got.size(), expected.size()) << what;
  ASSERT_EQ(got.type(), CV_8UC1) << what;
  EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0.0) << what;
}

// Every (left, up, upper-left) triple against the specification's pseudocode (PNG §9.4).
TEST(GreyPng, PaethPredictorIsTheSpecificationsForEveryTriple) {
  for (int a = 0; a < 256; ++a)
    for (int b = 0; b < 256; ++b)
      for (int c = 0; c < 256; ++c) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        const int expected = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
        if (PaethPredictor(a, b, c) != expected) FAIL() << a << " " << b << " " << c;
      }
}

TEST(GreyPng, EveryFilterAndSizeGivesLibpngsPixels) {
  const int filters[] = {PNG_FILTER_NONE, PNG_FILTER_SUB,   PNG_FILTER_UP,
                         PNG_FILTER_AVG,  PNG_FILTER_PAETH, PNG_ALL_FILTERS};
  const cv::Size sizes[] = {{1, 1}, {1, 9}, {9, 1}, {2, 3}, {37, 23}, {640, 480}};
  for (const cv::Size& size : sizes)
    for (const int filter : filters) {
      const std::string bytes = Encode(TestImage(size.width, size.height, size.area() + filter), filter);
      ExpectSamePixels(bytes, std::to_string(size.width) + "x" + std::to_string(size.height) +
                                  " filter mask " + std::to_string(filter));
    }
}

// The datasets' own files: a synthetic rendering is checked elsewhere (QuietPngDecoderMatchesOpenCv);
// here KITTI's grey frames from the shared data.
TEST(GreyPng, KittiFramesGiveLibpngsPixels) {
  VISMAP_REAL_DATA(dir, "kitti/sequences/01_frames_000000-000050/image_0");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".png" || files >= 5) continue;
    ExpectSamePixels(ReadFileBytes(e.path().string()), e.path().string());
    ++files;
  }
  EXPECT_EQ(files, 5);
}

TEST(GreyPng, OtherLayoutsAndDefectsAreLeftToLibpng) {
  const cv::Mat image = TestImage(37, 23, 1);
  const std::string good = Encode(image, PNG_ALL_FILTERS);
  cv::Mat untouched(2, 2, CV_8UC1, cv::Scalar(7));
  auto refused = [&](const std::string& bytes) {
    cv::Mat out = untouched;
    const bool ok = DecodeSimpleGreyPng(bytes, &out);
    return !ok && out.data == untouched.data;  // `out` left alone
  };
  EXPECT_TRUE(refused(Encode(image, PNG_ALL_FILTERS, 16)));                        // 16-bit
  EXPECT_TRUE(refused(Encode(image, PNG_ALL_FILTERS, 8, /*interlaced=*/true)));    // Adam7
  EXPECT_TRUE(refused(Encode(image, PNG_ALL_FILTERS, 8, false, /*gamma=*/true)));  // gAMA: libpng may convert
  cv::Mat colour(5, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  std::vector<uchar> colour_png;
  ASSERT_TRUE(cv::imencode(".png", colour, colour_png));
  EXPECT_TRUE(refused(std::string(colour_png.begin(), colour_png.end())));
  EXPECT_TRUE(refused(good.substr(0, good.size() / 2)));   // truncated
  EXPECT_TRUE(refused(good.substr(0, good.size() - 12)));  // no IEND
  std::string bad_crc = good;
  bad_crc[8 + 8 + 13] ^= 1;  // IHDR's CRC
  EXPECT_TRUE(refused(bad_crc));
  EXPECT_TRUE(refused("not a png at all"));
  // A flipped byte in the compressed data with its chunk CRC recomputed: zlib/Adler-32 decide.
  std::string bad_data = good;
  const size_t idat = bad_data.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  bad_data[idat + 4 + 10] ^= 0x40;
  const uint32_t length = (uint32_t{static_cast<uint8_t>(bad_data[idat - 4])} << 24) |
                          (uint32_t{static_cast<uint8_t>(bad_data[idat - 3])} << 16) |
                          (uint32_t{static_cast<uint8_t>(bad_data[idat - 2])} << 8) |
                          uint32_t{static_cast<uint8_t>(bad_data[idat - 1])};
  const uint32_t crc = libdeflate_crc32(0, bad_data.data() + idat, length + 4);
  for (int k = 0; k < 4; ++k)
    bad_data[idat + 4 + length + k] = static_cast<char>((crc >> (24 - 8 * k)) & 255);
  EXPECT_TRUE(refused(bad_data));  // a corrupt stream or another Adler-32
  cv::Mat fine;
  EXPECT_TRUE(DecodeSimpleGreyPng(good, &fine));  // and the untouched file decodes
}

}  // namespace
}  // namespace vismap::datasets
