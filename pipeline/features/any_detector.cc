#include "pipeline/features/any_detector.h"

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>

#include "pipeline/core/errors.h"
#include "pipeline/features/corners.h"
#include "pipeline/features/image_checks.h"
#include "pipeline/features/patch.h"
#include "pipeline/features/surf.h"

namespace vismap::features {
namespace {

GenericFeatures RunSurf(const cv::Mat& grey, const AnyDetectorConfig& config) {
  SurfOptions opt;
  if (std::isfinite(config.threshold)) opt.hessian_threshold = config.threshold;
  if (config.octaves > 0) opt.octaves = config.octaves;
  if (config.layers > 0) opt.octave_layers = config.layers;
  opt.upright = config.upright;
  opt.extended = config.extended;
  if (config.surf_geometry == "papers")
    opt.geometry = SurfGeometry::kPapers;
  else if (config.surf_geometry != "opencv")
    throw InputError("detect: SURF geometry '" + config.surf_geometry + "' is not opencv or papers");
  std::string error;
  if (!opt.Check(&error)) throw InputError("detect: " + error);
  const SurfFeatures f = DetectAndDescribeSurf(grey, opt);
  GenericFeatures out;
  out.descriptors = f.descriptors;
  for (const SurfKeypoint& k : f.keypoints)
    out.keypoints.push_back({k.x, k.y, k.size, k.angle, k.response, k.laplacian, k.scale});
  return out;
}

GenericFeatures RunCorners(const cv::Mat& grey, const AnyDetectorConfig& config, CornerDetector type) {
  CornerOptions opt;
  opt.detector = type;
  if (std::isfinite(config.threshold)) {
    if (type == CornerDetector::kFast)
      opt.fast_threshold = static_cast<int>(std::lround(config.threshold));
    else
      opt.harris_quality = config.threshold;
  }
  if (config.octaves > 0) opt.pyramid_levels = config.octaves;
  std::string error;
  if (!opt.Check(&error)) throw InputError("detect: " + error);
  const ImagePyramid pyramid = BuildPyramid(grey, opt.pyramid_levels);
  const std::vector<Corner> corners = DetectCorners(pyramid, opt);
  constexpr int kPatch = 8;
  GenericFeatures out;
  out.descriptors.create(0, kPatch * kPatch, CV_32F);
  for (const Corner& c : corners) {
    Patch patch;
    if (!ExtractPatch(pyramid.levels[c.level], c.level_x, c.level_y, kPatch, &patch)) continue;
    const float scale = static_cast<float>(1 << c.level);
    out.keypoints.push_back({c.x, c.y, kPatch * scale, 0.f, c.score, 0, scale});
    out.descriptors.push_back(cv::Mat(1, kPatch * kPatch, CV_32F, patch.values.data()).clone());
  }
  return out;
}

GenericFeatures RunSift(const cv::Mat& grey, const AnyDetectorConfig& config) {
  const int layers = config.layers > 0 ? config.layers : 3;
  const double contrast = std::isfinite(config.threshold) ? config.threshold : 0.04;
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(0, layers, contrast);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift->detectAndCompute(grey, cv::noArray(), keypoints, descriptors);
  GenericFeatures out;
  out.descriptors = descriptors.empty() ? cv::Mat(0, 128, CV_32F) : descriptors;
  for (const cv::KeyPoint& k : keypoints)
    out.keypoints.push_back({k.pt.x, k.pt.y, k.size, k.angle, k.response, 0, k.size / 2.f});
  return out;
}

// The strongest `n` by response (stable: ties keep detector order).
GenericFeatures KeepStrongest(GenericFeatures f, int n) {
  if (n <= 0 || static_cast<int>(f.keypoints.size()) <= n) return f;
  std::vector<int> order(f.keypoints.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return f.keypoints[a].response > f.keypoints[b].response; });
  GenericFeatures out;
  out.descriptors.create(0, f.descriptors.cols, CV_32F);
  for (int i = 0; i < n; ++i) {
    out.keypoints.push_back(f.keypoints[order[i]]);
    out.descriptors.push_back(f.descriptors.row(order[i]));
  }
  return out;
}

GenericFeatures DetectAny(const cv::Mat& grey, const AnyDetectorConfig& config) {
  if (config.detector == "surf") return RunSurf(grey, config);
  if (config.detector == "fast") return RunCorners(grey, config, CornerDetector::kFast);
  if (config.detector == "harris") return RunCorners(grey, config, CornerDetector::kHarris);
  if (config.detector == "sift") {
    if (grey.empty()) return GenericFeatures{{}, cv::Mat(0, 128, CV_32F)};
    return RunSift(grey, config);
  }
  throw InputError("detect: unknown detector '" + config.detector + "' (surf, harris, fast, sift)");
}

}  // namespace

GenericFeatures DetectAndDescribeAny(const cv::Mat& grey, const AnyDetectorConfig& config) {
  CheckGreyImage(grey, "detect");
  if (config.max_keypoints < 0) throw InputError("detect: max_keypoints must be >= 0");
  return KeepStrongest(DetectAny(grey, config), config.max_keypoints);
}

}  // namespace vismap::features
