#include "pipeline/features/corners.h"

#include <algorithm>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/core/errors.h"
#include "pipeline/features/harris_response.h"
#include "pipeline/features/image_checks.h"

namespace vismap::features {
namespace {

struct Candidate {
  int x, y;
  float score;
};

// Per grid cell, the strongest `max_per_cell` candidates (ties: row-major position). The
// candidates are bucketed by a counting sort into one reused array (no per-cell vectors),
// then only the top few of each cell are ordered.
void SpreadByGrid(const std::vector<Candidate>& candidates, int width, int height,
                  const CornerOptions& options, int level, std::vector<Corner>* out) {
  const int cell = options.grid_cell;
  const int cells_x = (width + cell - 1) / cell, cells_y = (height + cell - 1) / cell;
  thread_local std::vector<int> cell_start;
  thread_local std::vector<Candidate> bucketed;
  cell_start.assign(static_cast<size_t>(cells_x) * cells_y + 1, 0);
  for (const Candidate& c : candidates) ++cell_start[(c.y / cell) * cells_x + (c.x / cell) + 1];
  for (size_t i = 1; i < cell_start.size(); ++i) cell_start[i] += cell_start[i - 1];
  bucketed.resize(candidates.size());
  {
    thread_local std::vector<int> fill;
    fill.assign(cell_start.begin(), cell_start.end() - 1);
    for (const Candidate& c : candidates) bucketed[fill[(c.y / cell) * cells_x + (c.x / cell)]++] = c;
  }
  const float to_level0 = static_cast<float>(1 << level);
  auto stronger = [](const Candidate& a, const Candidate& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  };
  for (size_t g = 0; g + 1 < cell_start.size(); ++g) {
    Candidate* begin = bucketed.data() + cell_start[g];
    Candidate* end = bucketed.data() + cell_start[g + 1];
    const int keep = std::min<int>(options.max_per_cell, static_cast<int>(end - begin));
    // `stronger` is a total order (positions are unique), so the kept set and its order are
    // those of a full stable sort.
    std::partial_sort(begin, begin + keep, end, stronger);
    for (int i = 0; i < keep; ++i) {
      Corner c;
      c.level_x = begin[i].x;
      c.level_y = begin[i].y;
      c.level = level;
      c.score = begin[i].score;
      c.x = (begin[i].x + 0.5f) * to_level0 - 0.5f;
      c.y = (begin[i].y + 0.5f) * to_level0 - 0.5f;
      out->push_back(c);
    }
  }
}

std::vector<Candidate> FastCandidates(const cv::Mat& image, const CornerOptions& options) {
  std::vector<cv::KeyPoint> keypoints;
  cv::FAST(image, keypoints, options.fast_threshold, /*nonmaxSuppression=*/true,
           cv::FastFeatureDetector::TYPE_9_16);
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

std::vector<Candidate> HarrisCandidates(const cv::Mat& image, const CornerOptions& options) {
  // Per-thread scratch: valid until the next HarrisResponse call on this thread.
  float max_response = 0.f;
  const cv::Mat response = HarrisResponse(image, options.harris_block, options.harris_k, &max_response);
  std::vector<Candidate> out;
  if (!(max_response > 0.0)) return out;
  const float threshold = static_cast<float>(options.harris_quality * static_cast<double>(max_response));
  const int b = std::max(options.border, 1);
  // One row of keep flags computed without branches (vectorizes; most pixels above the
  // threshold are not maxima, so a branch per comparison mispredicts), then a scan for the
  // few set ones.
  thread_local std::vector<uint8_t> keep;
  keep.resize(image.cols);
  for (int y = b; y < image.rows - b; ++y) {
    const float* above = response.ptr<float>(y - 1);
    const float* row = response.ptr<float>(y);
    const float* below = response.ptr<float>(y + 1);
    for (int x = b; x < image.cols - b; ++x) {
      const float v = row[x];
      // Above the threshold and a 3x3 maximum; >= on one side so plateaus keep exactly one pixel.
      keep[x] = (v > threshold) & (v >= above[x - 1]) & (v >= above[x]) & (v >= above[x + 1]) &
                (v >= row[x - 1]) & (v > row[x + 1]) & (v > below[x - 1]) & (v > below[x]) &
                (v > below[x + 1]);
    }
    for (int x = b; x < image.cols - b; ++x)
      if (keep[x]) out.push_back({x, y, row[x]});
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
  if (!(harris_quality > 0.0 && harris_quality < 1.0))
    return fail("corners.harris_quality must be in (0, 1)");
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
    SpreadByGrid(candidates, image.cols, image.rows, options, level, &corners);
  }
  return corners;
}

std::vector<Corner> DetectCorners(const cv::Mat& grey, const CornerOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw InputError("corner options: " + error);
  return DetectCorners(BuildPyramid(grey, options.pyramid_levels), options);
}

}  // namespace vismap::features
