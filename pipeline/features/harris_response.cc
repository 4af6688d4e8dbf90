#include "pipeline/features/harris_response.h"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "pipeline/core/errors.h"

namespace vismap::features {
namespace {

// Per-thread buffers reused between calls: fresh multi-megabyte buffers each call cost more
// in page faults than the arithmetic on this VM (measured 3x).
struct HarrisScratch {
  std::vector<float> response;
  std::vector<float> ring;     // the last `block` rows of gx^2, gy^2, gx gy (3 planes)
  std::vector<float> columns;  // their column sums, zero-padded by `block` on each side
  std::vector<float> sums;     // one row of the block-wide sums of the column sums
};

// Row y's products (zero on the outermost rows and columns, as central differences need
// both neighbours).
void GradientProducts(const cv::Mat& grey, int y, float* __restrict xx, float* __restrict yy,
                      float* __restrict xy) {
  const int w = grey.cols, h = grey.rows;
  if (y == 0 || y + 1 >= h) {
    std::fill(xx, xx + w, 0.f);
    std::fill(yy, yy + w, 0.f);
    std::fill(xy, xy + w, 0.f);
    return;
  }
  xx[0] = yy[0] = xy[0] = xx[w - 1] = yy[w - 1] = xy[w - 1] = 0.f;
  const uint8_t* __restrict up = grey.ptr<uint8_t>(y - 1);
  const uint8_t* __restrict row = grey.ptr<uint8_t>(y);
  const uint8_t* __restrict down = grey.ptr<uint8_t>(y + 1);
  for (int x = 1; x + 1 < w; ++x) {
    const float gx = static_cast<float>(static_cast<int>(row[x + 1]) - row[x - 1]);
    const float gy = static_cast<float>(static_cast<int>(down[x]) - up[x]);
    xx[x] = gx * gx;
    yy[x] = gy * gy;
    xy[x] = gx * gy;
  }
}

void Add(const float* __restrict from, float* __restrict to, int n) {
  for (int i = 0; i < n; ++i) to[i] += from[i];
}
void Subtract(const float* __restrict from, float* __restrict to, int n) {
  for (int i = 0; i < n; ++i) to[i] -= from[i];
}

}  // namespace

// One pass down the image: each row's gradient products enter a ring of `block` rows and
// running column sums (the row leaving the window is subtracted), and block-wide horizontal
// sums of those give M. Every value is an integer (|gx gy| <= 255^2, a 15x15 window sum
// < 2^24, as is every partial sum on the way), so the float arithmetic is exact and R equals,
// bit for bit, the same formula evaluated on cv::boxFilter sums of the float products.
cv::Mat HarrisResponse(const cv::Mat& grey, int block, double k, float* max_response) {
  VISMAP_CHECK(grey.type() == CV_8UC1 && !grey.empty(), "HarrisResponse needs a non-empty CV_8UC1 image");
  VISMAP_CHECK(block >= 2 && block <= 15, "Harris block " << block << " outside 2..15");
  const int w = grey.cols, h = grey.rows;
  const int anchor = block / 2;
  thread_local HarrisScratch s;
  const size_t plane = static_cast<size_t>(w) * h;
  if (s.response.size() < plane) s.response.resize(plane);
  const size_t ring_plane = static_cast<size_t>(block) * w;
  s.ring.assign(3 * ring_plane, 0.f);
  const int padded = w + 2 * block;
  s.columns.assign(3 * static_cast<size_t>(padded), 0.f);
  s.sums.resize(3 * static_cast<size_t>(w));
  float* col[3] = {s.columns.data() + block, s.columns.data() + block + padded,
                   s.columns.data() + block + 2 * padded};
  float* sum[3] = {s.sums.data(), s.sums.data() + w, s.sums.data() + 2 * w};
  auto ring_row = [&](int p, int y) { return s.ring.data() + p * ring_plane + (y % block) * w; };

  cv::Mat response(h, w, CV_32F, s.response.data());
  const float kf = static_cast<float>(k);
  float lane_max[4] = {0.f, 0.f, 0.f, 0.f};
  // Output row y sums rows [y - anchor, y - anchor + block); rows outside the image are zero.
  // Prime the window with rows [0, block - anchor - 1).
  for (int y = 0; y < std::min(h, block - anchor - 1); ++y) {
    GradientProducts(grey, y, ring_row(0, y), ring_row(1, y), ring_row(2, y));
    for (int p = 0; p < 3; ++p) Add(ring_row(p, y), col[p], w);
  }
  for (int y = 0; y < h; ++y) {
    const int leaving = y - anchor - 1, entering = y - anchor + block - 1;
    if (leaving >= 0)
      for (int p = 0; p < 3; ++p) Subtract(ring_row(p, leaving), col[p], w);
    if (entering < h) {
      GradientProducts(grey, entering, ring_row(0, entering), ring_row(1, entering), ring_row(2, entering));
      for (int p = 0; p < 3; ++p) Add(ring_row(p, entering), col[p], w);
    }
    // Horizontal window sums, one shifted pass per window column; the zero padding stands
    // for the columns outside the image.
    for (int p = 0; p < 3; ++p) {
      std::copy(col[p] - anchor, col[p] - anchor + w, sum[p]);
      for (int j = 1 - anchor; j < block - anchor; ++j) Add(col[p] + j, sum[p], w);
    }
    const float* __restrict a = sum[0];
    const float* __restrict b = sum[1];
    const float* __restrict c = sum[2];
    float* __restrict r = response.ptr<float>(y);
    for (int x = 0; x < w; ++x) r[x] = a[x] * b[x] - c[x] * c[x] - kf * (a[x] + b[x]) * (a[x] + b[x]);
    // Four independent running maxima (the order of a max does not matter): a shorter
    // dependency chain than one.
    int x = 0;
    for (; x + 4 <= w; x += 4)
      for (int j = 0; j < 4; ++j) lane_max[j] = lane_max[j] < r[x + j] ? r[x + j] : lane_max[j];
    for (; x < w; ++x) lane_max[0] = std::max(lane_max[0], r[x]);
  }
  if (max_response)
    *max_response = std::max(std::max(lane_max[0], lane_max[1]), std::max(lane_max[2], lane_max[3]));
  return response;
}

}  // namespace vismap::features
