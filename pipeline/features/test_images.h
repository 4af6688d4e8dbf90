// Deterministic synthetic images shared by the feature tests and benchmarks.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace vismap::features {

// Smooth random texture (three blurred noise layers), 8-bit, the same for the same seed.
cv::Mat TexturedTestImage(int width, int height, uint32_t seed);

}  // namespace vismap::features
