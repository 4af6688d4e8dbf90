#include "pipeline/features/corners.h"

#include <algorithm>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/core/errors.h"
#include "pipeline/features/image_checks.h"

namespace vismap::features {
namespace {

struct Candidate {
  int x, y;
  float score;
};

// Per grid cell, the strongest `max_per_cell` candidates (ties: row-major position).
void SpreadByGrid(std::vector<Candidate> candidates, int width, int height, const CornerOptions& options,
                  int level, std::vector<Corner>* out) {
  const int cell = options.grid_cell;
  const int cells_x = (width + cell - 1) / cell, cells_y = (height + cell - 1) / cell;
  std::vector<std::vector<Candidate>> grid(static_cast<size_t>(cells_x) * cells_y);
  for (const Candidate& c : candidates) grid[(c.y / cell) * cells_x + (c.x / cell)].push_back(c);
  const float to_level0 = static_cast<float>(1 << level);
  for (auto& bucket : grid) {
    std::stable_sort(bucket.begin(), bucket.end(), [](const Candidate& a, const Candidate& b) {
      if (a.score != b.score) return a.score > b.score;
      return a.y != b.y ? a.y < b.y : a.x < b.x;
    });
    const int keep = std::min<int>(options.max_per_cell, static_cast<int>(bucket.size()));
    for (int i = 0; i < keep; ++i) {
      Corner c;
      c.level_x = bucket[i].x;
      c.level_y = bucket[i].y;
      c.level = level;
      c.score = bucket[i].score;
      c.x = (bucket[i].x + 0.5f) * to_level0 - 0.5f;
      c.y = (bucket[i].y + 0.5f) * to_level0 - 0.5f;
      out->push_back(c);
    }
  }
}

std::vector<Candidate> FastCandidates(const cv::Mat& image, const CornerOptions& options) {
  std::vector<cv::KeyPoint> keypoints;
  cv::FAST(image, keypoints, options.fast_threshold, /*nonmaxSuppression=*/true, cv::FastFeatureDetector::TYPE_9_16);
  std::vector<Candidate> out;
  out.reserve(keypoints.size());
  for (const cv::KeyPoint& kp : keypoints) {
    const int x = cvRound(kp.pt.x), y = cvRound(kp.pt.y);
    if (x < options.border || y < options.border || x >= image.cols - options.border ||
        y >= image.rows - options.border)
      continue;
    out.push_back({x, y, kp.response});
  }
  return out;
}

// Harris & Stephens (1988): R = det(M) - k trace(M)^2, M the block x block sum of the
// structure tensor of central-difference gradients. Written here because OpenCV's
// cornerHarris (Sobel in float) was several times slower on the benchmark image.
// The response lives in per-thread scratch reused between calls: fresh multi-megabyte
// buffers each call cost more in page faults than the arithmetic (measured 3x).
cv::Mat HarrisResponse(const cv::Mat& image, int block, double k) {
  const int w = image.cols, h = image.rows;
  thread_local std::vector<float> scratch;
  const size_t plane = static_cast<size_t>(w) * h;
  if (scratch.size() < 4 * plane) scratch.resize(4 * plane);
  cv::Mat xx(h, w, CV_32F, scratch.data()), yy(h, w, CV_32F, scratch.data() + plane);
  cv::Mat xy(h, w, CV_32F, scratch.data() + 2 * plane), response(h, w, CV_32F, scratch.data() + 3 * plane);
  xx.row(0).setTo(0), yy.row(0).setTo(0), xy.row(0).setTo(0);
  xx.row(h - 1).setTo(0), yy.row(h - 1).setTo(0), xy.row(h - 1).setTo(0);
  for (int y = 1; y + 1 < h; ++y) {
    const uint8_t* up = image.ptr<uint8_t>(y - 1);
    const uint8_t* row = image.ptr<uint8_t>(y);
    const uint8_t* down = image.ptr<uint8_t>(y + 1);
    float* pxx = xx.ptr<float>(y);
    float* pyy = yy.ptr<float>(y);
    float* pxy = xy.ptr<float>(y);
    pxx[0] = pyy[0] = pxy[0] = pxx[w - 1] = pyy[w - 1] = pxy[w - 1] = 0.f;
    for (int x = 1; x + 1 < w; ++x) {
      const float gx = static_cast<float>(row[x + 1] - row[x - 1]);
      const float gy = static_cast<float>(down[x] - up[x]);
      pxx[x] = gx * gx;
      pyy[x] = gy * gy;
      pxy[x] = gx * gy;
    }
  }
  const cv::Size window(block, block);
  cv::boxFilter(xx, xx, CV_32F, window, cv::Point(-1, -1), /*normalize=*/false, cv::BORDER_CONSTANT);
  cv::boxFilter(yy, yy, CV_32F, window, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::boxFilter(xy, xy, CV_32F, window, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  const float kf = static_cast<float>(k);
  for (int y = 0; y < h; ++y) {
    const float* a = xx.ptr<float>(y);
    const float* b = yy.ptr<float>(y);
    const float* c = xy.ptr<float>(y);
    float* r = response.ptr<float>(y);
    for (int x = 0; x < w; ++x) r[x] = a[x] * b[x] - c[x] * c[x] - kf * (a[x] + b[x]) * (a[x] + b[x]);
  }
  return response;
}

std::vector<Candidate> HarrisCandidates(const cv::Mat& image, const CornerOptions& options) {
  // Per-thread scratch: valid until the next HarrisResponse call on this thread.
  const cv::Mat response = HarrisResponse(image, options.harris_block, options.harris_k);
  double max_response = 0.0;
  cv::minMaxLoc(response, nullptr, &max_response);
  std::vector<Candidate> out;
  if (!(max_response > 0.0)) return out;
  const float threshold = static_cast<float>(options.harris_quality * max_response);
  const int b = std::max(options.border, 1);
  for (int y = b; y < image.rows - b; ++y) {
    const float* above = response.ptr<float>(y - 1);
    const float* row = response.ptr<float>(y);
    const float* below = response.ptr<float>(y + 1);
    for (int x = b; x < image.cols - b; ++x) {
      const float v = row[x];
      if (!(v > threshold)) continue;
      // 3x3 non-maximum suppression; >= on one side so plateaus keep exactly one pixel.
      if (v < above[x - 1] || v < above[x] || v < above[x + 1] || v < row[x - 1] || v <= row[x + 1] ||
          v <= below[x - 1] || v <= below[x] || v <= below[x + 1])
        continue;
      out.push_back({x, y, v});
    }
  }
  return out;
}

}  // namespace

bool CornerOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (pyramid_levels < 1 || pyramid_levels > 8) return fail("corners.pyramid_levels must be in 1..8");
  if (fast_threshold < 1 || fast_threshold > 255) return fail("corners.fast_threshold must be in 1..255");
  if (harris_block < 2 || harris_block > 15) return fail("corners.harris_block must be in 2..15");
  if (!(harris_quality > 0.0 && harris_quality < 1.0)) return fail("corners.harris_quality must be in (0, 1)");
  if (grid_cell < 4) return fail("corners.grid_cell must be >= 4");
  if (max_per_cell < 1) return fail("corners.max_per_cell must be >= 1");
  if (border < 3) return fail("corners.border must be >= 3 (FAST's circle)");
  return true;
}

ImagePyramid BuildPyramid(const cv::Mat& grey, int levels) {
  CheckGreyImage(grey, "BuildPyramid");
  ImagePyramid pyramid;
  if (grey.empty() || levels < 1) return pyramid;
  pyramid.levels.push_back(grey);
  while (pyramid.size() < levels) {
    const cv::Mat& last = pyramid.levels.back();
    if (last.cols / 2 < 16 || last.rows / 2 < 16) break;
    cv::Mat half;
    // INTER_AREA at exactly 1/2 averages 2x2 blocks (PTAM's halfSample).
    cv::resize(last, half, cv::Size(last.cols / 2, last.rows / 2), 0, 0, cv::INTER_AREA);
    pyramid.levels.push_back(half);
  }
  return pyramid;
}

std::vector<Corner> DetectCorners(const ImagePyramid& pyramid, const CornerOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw InputError("corner options: " + error);
  std::vector<Corner> corners;
  for (int level = 0; level < pyramid.size(); ++level) {
    const cv::Mat& image = pyramid.levels[level];
    CheckGreyImage(image, "DetectCorners");
    if (image.cols <= 2 * options.border || image.rows <= 2 * options.border) continue;
    std::vector<Candidate> candidates = options.detector == CornerDetector::kFast
                                            ? FastCandidates(image, options)
                                            : HarrisCandidates(image, options);
    SpreadByGrid(std::move(candidates), image.cols, image.rows, options, level, &corners);
  }
  return corners;
}

std::vector<Corner> DetectCorners(const cv::Mat& grey, const CornerOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw InputError("corner options: " + error);
  return DetectCorners(BuildPyramid(grey, options.pyramid_levels), options);
}

}  // namespace vismap::features
