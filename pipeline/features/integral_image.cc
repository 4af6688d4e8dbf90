#include "pipeline/features/integral_image.h"

#include <algorithm>

#include "pipeline/features/image_checks.h"

namespace vismap::features {

void IntegralImage::Reset(const cv::Mat& grey) {
  CheckGreyImage(grey, "IntegralImage");
  width_ = height_ = stride_ = 0;
  if (grey.empty()) return;
  width_ = grey.cols;
  height_ = grey.rows;
  stride_ = width_ + 1;
  // Every element but the zero first row and column is written below: a reused table (same
  // size) is not filled first (the fill was 3 % of the features stage, issue 12).
  data_.resize(static_cast<size_t>(stride_) * (height_ + 1));
  std::fill(data_.begin(), data_.begin() + stride_, 0u);
  for (int y = 0; y < height_; ++y) {
    const uint8_t* row = grey.ptr<uint8_t>(y);
    const uint32_t* above = data_.data() + static_cast<size_t>(y) * stride_;
    uint32_t* out = data_.data() + static_cast<size_t>(y + 1) * stride_;
    out[0] = 0u;
    uint32_t row_sum = 0;
    for (int x = 0; x < width_; ++x) {
      row_sum += row[x];
      out[x + 1] = above[x + 1] + row_sum;  // wraps mod 2^32 on huge images; box sums stay exact
    }
  }
}

}  // namespace vismap::features
