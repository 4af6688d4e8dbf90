#include "pipeline/features/image_checks.h"

#include "pipeline/core/errors.h"

namespace vismap::features {

void CheckGreyImage(const cv::Mat& image, const std::string& who) {
  if (image.empty()) return;
  if (image.type() != CV_8UC1) {
    throw InputError(who + ": image must be 8-bit single-channel greyscale (got depth " +
                     std::to_string(image.depth()) + " with " + std::to_string(image.channels()) +
                     " channels)");
  }
}

}  // namespace vismap::features
