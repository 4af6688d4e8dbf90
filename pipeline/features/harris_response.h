// The Harris & Stephens (1988) corner response R = det(M) - k trace(M)^2 of every pixel,
// M the block x block sum of the structure tensor of central-difference gradients
// (gx = I(x+1,y) - I(x-1,y), gy = I(x,y+1) - I(x,y-1); zero on the outermost rows/columns;
// the window is [p - block/2, p - block/2 + block) as cv::boxFilter's default anchor, zero
// outside the image). Written here: OpenCV's cornerHarris (Sobel in float) was about 3x
// slower on the benchmark image, and this one pass is faster again than box filters.
//
// API note:
//   float max_r;  cv::Mat r = HarrisResponse(grey, 3, 0.04, &max_r);   // CV_32F, grey's size
// The returned matrix is per-thread scratch: valid until the next call on the same thread.
#pragma once

#include <opencv2/core.hpp>

namespace vismap::features {

// grey: CV_8UC1, at least 1x1; block in 2..15 (CornerOptions::Check). `max_response`, when
// given, receives the largest response, or 0 when none is positive.
cv::Mat HarrisResponse(const cv::Mat& grey, int block, double k, float* max_response);

}  // namespace vismap::features
