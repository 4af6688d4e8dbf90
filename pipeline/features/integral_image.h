// Integral image (summed-area table) of an 8-bit greyscale image, the basis of SURF's box
// filters (Bay et al., CVIU 2008, §2.1; Viola & Jones 2001).
//
//   IntegralImage ii(grey);               // grey: CV_8UC1
//   float s = ii.BoxSum(x0, y0, w, h);    // sum of pixels [x0, x0+w) x [y0, y0+h)
//
// Entries are uint32 and box sums are formed with modular (wrap-around) arithmetic, which
// is exact whenever the true box sum is < 2^32 (any box of fewer than 16.8 M pixels), so
// large images cannot overflow the result.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace vismap::features {

class IntegralImage {
 public:
  IntegralImage() = default;
  // `grey` must be CV_8UC1 (InputError otherwise); an empty image gives an empty table.
  explicit IntegralImage(const cv::Mat& grey) { Reset(grey); }
  // Recomputes the table for `grey`, reusing this object's memory.
  void Reset(const cv::Mat& grey);

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return width_ == 0 || height_ == 0; }

  // Sum over [x0, x0+w) x [y0, y0+h). The box must lie inside the image (unchecked: hot path).
  float BoxSum(int x0, int y0, int w, int h) const {
    const uint32_t* top = data_.data() + static_cast<size_t>(y0) * stride_ + x0;
    const uint32_t* bottom = top + static_cast<size_t>(h) * stride_;
    return static_cast<float>(bottom[w] - bottom[0] - top[w] + top[0]);
  }
  bool BoxInside(int x0, int y0, int w, int h) const {
    return x0 >= 0 && y0 >= 0 && w >= 0 && h >= 0 && x0 + w <= width_ && y0 + h <= height_;
  }
  // The table itself: (height+1) rows of `stride()` entries; entry (y, x) = sum of pixels
  // with row < y and column < x.
  const uint32_t* data() const { return data_.data(); }
  int stride() const { return stride_; }

 private:
  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;
  std::vector<uint32_t> data_;
};

}  // namespace vismap::features
