#include "pipeline/features/homography_eval.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <Eigen/Dense>

#include "pipeline/features/matching.h"

namespace vismap::features {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Mapped {
  int index;       // into the keypoint list of image 1
  double x, y;     // in image 2
  double radius;   // mapped region radius, image-2 pixels
};

Eigen::Vector2d Apply(const Eigen::Matrix3d& h, double x, double y) {
  const Eigen::Vector3d p = h * Eigen::Vector3d(x, y, 1.0);
  return p.head<2>() / p.z();
}

// sqrt |det J| of the homography at (x, y): the local area scale.
double LocalScale(const Eigen::Matrix3d& h, double x, double y) {
  const Eigen::Vector3d p = h * Eigen::Vector3d(x, y, 1.0);
  const double w = p.z();
  Eigen::Matrix2d j;
  j << (h(0, 0) * w - p.x() * h(2, 0)) / (w * w), (h(0, 1) * w - p.x() * h(2, 1)) / (w * w),
      (h(1, 0) * w - p.y() * h(2, 0)) / (w * w), (h(1, 1) * w - p.y() * h(2, 1)) / (w * w);
  return std::sqrt(std::abs(j.determinant()));
}

bool Inside(double x, double y, const cv::Size& size) {
  return x >= 0 && y >= 0 && x <= size.width - 1 && y <= size.height - 1;
}

}  // namespace

double CircleOverlapError(double r1, double r2, double d) {
  const double a1 = kPi * r1 * r1, a2 = kPi * r2 * r2;
  double inter;
  if (d >= r1 + r2) {
    inter = 0.0;
  } else if (d <= std::abs(r1 - r2)) {
    inter = std::min(a1, a2);
  } else {
    // Lens area of two intersecting circles.
    const double c1 = std::clamp((d * d + r1 * r1 - r2 * r2) / (2 * d * r1), -1.0, 1.0);
    const double c2 = std::clamp((d * d + r2 * r2 - r1 * r1) / (2 * d * r2), -1.0, 1.0);
    const double k = (-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2);
    inter = r1 * r1 * std::acos(c1) + r2 * r2 * std::acos(c2) - 0.5 * std::sqrt(std::max(0.0, k));
  }
  return 1.0 - inter / (a1 + a2 - inter);
}

HomographyEvalResult EvaluateHomographyPair(const GenericFeatures& f1, const cv::Size& size1, const GenericFeatures& f2,
                                            const cv::Size& size2, const Eigen::Matrix3d& image2_from_image1,
                                            const HomographyEvalOptions& options) {
  const Eigen::Matrix3d image1_from_image2 = image2_from_image1.inverse();
  // Keypoints of the common part: image-1 points that land in image 2 and vice versa.
  std::vector<Mapped> mapped1;
  for (size_t i = 0; i < f1.keypoints.size(); ++i) {
    const GenericKeypoint& k = f1.keypoints[i];
    const Eigen::Vector2d p = Apply(image2_from_image1, k.x, k.y);
    if (!Inside(p.x(), p.y(), size2)) continue;
    mapped1.push_back({static_cast<int>(i), p.x(), p.y(),
                       options.region_factor * k.scale * LocalScale(image2_from_image1, k.x, k.y)});
  }
  std::vector<int> common2;
  for (size_t j = 0; j < f2.keypoints.size(); ++j) {
    const Eigen::Vector2d p = Apply(image1_from_image2, f2.keypoints[j].x, f2.keypoints[j].y);
    if (Inside(p.x(), p.y(), size1)) common2.push_back(static_cast<int>(j));
  }
  HomographyEvalResult result;
  result.n1 = static_cast<int>(mapped1.size());
  result.n2 = static_cast<int>(common2.size());
  const int denominator = std::min(result.n1, result.n2);
  if (denominator == 0) return result;

  // Image-2 keypoints sorted by x for a window search; the window bounds the sum of radii.
  std::vector<int> by_x = common2;
  std::sort(by_x.begin(), by_x.end(), [&](int a, int b) { return f2.keypoints[a].x < f2.keypoints[b].x; });
  double max_r2 = 0.0;
  for (int j : common2) max_r2 = std::max(max_r2, options.region_factor * f2.keypoints[j].scale);
  auto overlap_error = [&](const Mapped& m, int j) {
    const GenericKeypoint& k2 = f2.keypoints[j];
    const double norm = options.normalized_radius / m.radius;
    const double d = std::hypot(m.x - k2.x, m.y - k2.y) * norm;
    return CircleOverlapError(options.normalized_radius, options.region_factor * k2.scale * norm, d);
  };
  std::vector<std::tuple<double, int, int>> candidates;  // (error, i in f1, j in f2)
  for (size_t m = 0; m < mapped1.size(); ++m) {
    const Mapped& mp = mapped1[m];
    const double reach = mp.radius + max_r2;
    auto it = std::lower_bound(by_x.begin(), by_x.end(), mp.x - reach,
                               [&](int j, double v) { return f2.keypoints[j].x < v; });
    for (; it != by_x.end() && f2.keypoints[*it].x <= mp.x + reach; ++it) {
      const double e = overlap_error(mp, *it);
      if (e < options.max_overlap_error) candidates.emplace_back(e, mp.index, *it);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> used1(f1.keypoints.size(), false), used2(f2.keypoints.size(), false);
  for (const auto& [e, i, j] : candidates) {
    if (used1[i] || used2[j]) continue;
    used1[i] = used2[j] = true;
    ++result.correspondences;
  }
  result.repeatability = static_cast<double>(result.correspondences) / denominator;

  // Mutual nearest neighbours (exact) between the common-part descriptors.
  if (f1.descriptors.rows == static_cast<int>(f1.keypoints.size()) &&
      f2.descriptors.rows == static_cast<int>(f2.keypoints.size()) && f1.descriptors.cols == f2.descriptors.cols) {
    cv::Mat d1(0, f1.descriptors.cols, CV_32F), d2(0, f2.descriptors.cols, CV_32F);
    for (const Mapped& m : mapped1) d1.push_back(f1.descriptors.row(m.index));
    for (int j : common2) d2.push_back(f2.descriptors.row(j));
    MatchOptions opt;
    opt.matcher = MatcherType::kBruteForce;
    opt.ratio = 1.0;
    opt.mutual = true;
    opt.laplacian = false;
    const std::vector<DescriptorMatch> matches = MatchDescriptors(d1, d2, opt);
    result.matches = static_cast<int>(matches.size());
    for (const DescriptorMatch& m : matches)
      if (overlap_error(mapped1[m.query], common2[m.train]) < options.max_overlap_error) ++result.correct_matches;
  }
  result.matching_score = static_cast<double>(result.correct_matches) / denominator;
  return result;
}

}  // namespace vismap::features
