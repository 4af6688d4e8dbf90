// Input checks shared by the feature detectors: one place that says what an image must be.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace vismap::features {

// Throws InputError "<who>: image must be 8-bit single-channel (got ...)" unless `image` is
// empty or CV_8UC1. Empty images are allowed: detectors return no features for them.
void CheckGreyImage(const cv::Mat& image, const std::string& who);

}  // namespace vismap::features
