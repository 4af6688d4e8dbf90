#include "pipeline/features/patch.h"

#include <cmath>
#include <cstdint>
#include <limits>

#include "pipeline/core/errors.h"

namespace vismap::features {
namespace {

bool Fits(const cv::Mat& grey, int x, int y, int size) {
  const int x0 = x - size / 2, y0 = y - size / 2;
  return !grey.empty() && grey.type() == CV_8UC1 && size > 0 && x0 >= 0 && y0 >= 0 &&
         x0 + size <= grey.cols && y0 + size <= grey.rows;
}

}  // namespace

bool PatchFits(const cv::Mat& grey, int x, int y, int size) { return Fits(grey, x, y, size); }

bool ExtractPatch(const cv::Mat& grey, int x, int y, int size, Patch* patch) {
  VISMAP_CHECK(patch != nullptr, "patch must not be null");
  *patch = Patch();
  if (!Fits(grey, x, y, size)) return false;
  patch->size = size;
  patch->values.resize(static_cast<size_t>(size) * size);
  double sum = 0.0;
  for (int r = 0; r < size; ++r) {
    const uint8_t* row = grey.ptr<uint8_t>(y - size / 2 + r) + (x - size / 2);
    for (int c = 0; c < size; ++c) {
      patch->values[r * size + c] = row[c];
      sum += row[c];
    }
  }
  patch->mean = static_cast<float>(sum / (size * size));
  return true;
}

float Zmssd(const Patch& a, const Patch& b) {
  VISMAP_CHECK(a.size == b.size && !a.empty(), "ZMSSD needs two patches of the same size");
  // Eq. 3.7, accumulated in double: sum ((a - mean_a) - (b - mean_b))^2.
  const double offset = static_cast<double>(a.mean) - b.mean;
  double sum = 0.0;
  for (size_t i = 0; i < a.values.size(); ++i) {
    const double d = static_cast<double>(a.values[i]) - b.values[i] - offset;
    sum += d * d;
  }
  return static_cast<float>(sum);
}

float ZmssdAt(const cv::Mat& grey, const Patch& templ, int x, int y) {
  if (templ.empty() || !Fits(grey, x, y, templ.size)) return std::numeric_limits<float>::infinity();
  const int n = templ.size;
  // sum (t - I)^2 - n^2 (mean_t - mean_I)^2 equals Eq. 3.7; one pass over the image patch.
  // Templates hold grey levels (ExtractPatch, a map point's 8-bit patch), so the sums are
  // integers: accumulated in int64 they are exact, the same as the double sums they replace,
  // and the loop vectorizes.
  int64_t sum_i = 0, sum_diff2 = 0;
  for (int r = 0; r < n; ++r) {
    const uint8_t* row = grey.ptr<uint8_t>(y - n / 2 + r) + (x - n / 2);
    const float* t = templ.values.data() + r * n;
    int32_t row_i = 0, row_diff2 = 0;  // at most 255 * n and 255^2 * n per row
    for (int c = 0; c < n; ++c) {
      const int32_t d = static_cast<int32_t>(t[c]) - row[c];
      row_i += row[c];
      row_diff2 += d * d;
    }
    sum_i += row_i;
    sum_diff2 += row_diff2;
  }
  const double count = static_cast<double>(n) * n;
  const double mean_diff = templ.mean - static_cast<double>(sum_i) / count;
  return static_cast<float>(std::max(0.0, static_cast<double>(sum_diff2) - count * mean_diff * mean_diff));
}

PatchMatch SearchPatch(const cv::Mat& grey, const Patch& templ, double predicted_x, double predicted_y,
                       const PatchSearchOptions& options, const std::vector<cv::Point>* candidates) {
  PatchMatch best;
  best.zmssd = std::numeric_limits<float>::infinity();
  if (templ.empty() || grey.empty()) return best;
  const int cx = static_cast<int>(std::lround(predicted_x)), cy = static_cast<int>(std::lround(predicted_y));
  auto consider = [&](int x, int y) {
    const float d = ZmssdAt(grey, templ, x, y);
    if (d < best.zmssd) {
      best.zmssd = d;
      best.x = x;
      best.y = y;
    }
  };
  if (candidates == nullptr) {
    for (int y = cy - options.radius; y <= cy + options.radius; ++y)
      for (int x = cx - options.radius; x <= cx + options.radius; ++x) consider(x, y);
  } else {
    for (const cv::Point& p : *candidates)
      if (std::abs(p.x - cx) <= options.radius && std::abs(p.y - cy) <= options.radius) consider(p.x, p.y);
  }
  best.found = std::isfinite(best.zmssd) &&
               best.zmssd < options.max_mean_zmssd * templ.size * templ.size;
  return best;
}

}  // namespace vismap::features
