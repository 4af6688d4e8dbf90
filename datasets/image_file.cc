#include "datasets/image_file.h"

#include <png.h>

#include <cstring>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "datasets/grey_png.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"

namespace vismap::datasets {
namespace {

cv::Mat DecodePng(const std::string& path, const std::string& bytes) {
  png_image image;
  std::memset(&image, 0, sizeof(image));
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()))
    ThrowInputError(path, 0, std::string("corrupt PNG (") + image.message + ")");
  struct Free {
    png_image* image;
    ~Free() { png_image_free(image); }
  } free_image{&image};
  if (image.format & PNG_FORMAT_FLAG_LINEAR) ThrowInputError(path, 0, "expected an 8-bit image");
  if (image.format & PNG_FORMAT_FLAG_ALPHA)
    ThrowInputError(path, 0, "expected a greyscale image (it has alpha)");
  const bool colour = (image.format & PNG_FORMAT_FLAG_COLOR) != 0;
  image.format = colour ? PNG_FORMAT_BGR : PNG_FORMAT_GRAY;
  cv::Mat decoded(static_cast<int>(image.height), static_cast<int>(image.width), colour ? CV_8UC3 : CV_8UC1);
  if (!png_image_finish_read(&image, nullptr, decoded.data, static_cast<png_int_32>(decoded.step[0]),
                             nullptr))
    ThrowInputError(path, 0, std::string("unreadable or truncated image (") + image.message + ")");
  if (image.warning_or_error & PNG_IMAGE_ERROR)
    ThrowInputError(path, 0, std::string("corrupt PNG (") + image.message + ")");
  if (!colour) return decoded;
  cv::Mat grey;
  cv::cvtColor(decoded, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

}  // namespace

cv::Mat ReadGreyImageFile(const std::string& path) {
  const std::string bytes = ReadFileBytes(path);
  static const unsigned char kPngSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngSignature, 8) == 0) {
    cv::Mat grey;
    if (DecodeSimpleGreyPng(bytes, &grey)) return grey;  // the datasets' layout, fast
    return DecodePng(path, bytes);
  }
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  cv::Mat image;
  try {
    image = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) ThrowInputError(path, 0, "unreadable or truncated image");
  if (image.depth() != CV_8U) ThrowInputError(path, 0, "expected an 8-bit image");
  if (image.channels() == 3) {
    cv::Mat grey;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    return grey;
  }
  if (image.channels() != 1) ThrowInputError(path, 0, "expected a greyscale image");
  return image;
}

}  // namespace vismap::datasets
