#include "pipeline/features/stereo_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Dense>

#include "pipeline/core/errors.h"

namespace vismap::features {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

float DescriptorDistance(const cv::Mat& a, int i, const cv::Mat& b, int j) {
  const float* p = a.ptr<float>(i);
  const float* q = b.ptr<float>(j);
  float sum = 0.f;
  for (int k = 0; k < a.cols; ++k) {
    const float d = p[k] - q[k];
    sum += d * d;
  }
  return std::sqrt(sum);
}

// Narrows [*begin, *end) of `by_y` (right points by y) to the rows an epipolar line can pass
// within the band over |disparity| <= max_disparity: A x + B y + C = 0 at distance <= band is
// linear in x, so its y range over the disparity range is spanned by the four corner values.
// A superset (a 1e-3 px margin for rounding): every point in it still gets the exact tests, in
// the same order, so the matches are those of the whole scan. A line too steep for rows (a
// vertical baseline) or not finite keeps the whole scan.
void EpipolarRows(const StereoGeometry::Line& line, const cv::Point2f& pl, const StereoMatchOptions& options,
                  const StereoSide& right, const std::vector<int>& by_y, size_t* begin, size_t* end) {
  const Eigen::Vector3d& c = line.coefficients;
  if (!(line.norm > 0.0) || !(std::abs(c.y()) > 1e-3 * line.norm)) return;
  const double reach = options.epipolar_band * line.norm;
  const double x_margin = 1e-3 + 1e-9 * options.max_disparity;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const double x : {pl.x - options.max_disparity - x_margin, pl.x + options.max_disparity + x_margin}) {
    for (const double side : {-reach, reach}) {
      const double y = (side - c.x() * x - c.z()) / c.y();
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
  }
  if (!std::isfinite(lo) || !std::isfinite(hi)) return;
  lo -= 1e-3;
  hi += 1e-3;
  *begin =
      std::lower_bound(by_y.begin(), by_y.end(), lo, [&](int i, double v) { return right.points[i].y < v; }) -
      by_y.begin();
  *end =
      std::upper_bound(by_y.begin(), by_y.end(), hi, [&](double v, int i) { return v < right.points[i].y; }) -
      by_y.begin();
}

void CheckSide(const StereoSide& side, StereoCost cost, const char* which) {
  const int n = static_cast<int>(side.points.size());
  if (cost == StereoCost::kDescriptor) {
    if (n > 0 && (side.descriptors.rows != n || side.descriptors.type() != CV_32F))
      throw InputError(std::string("MatchStereo: ") + which + " descriptors must be CV_32F with one row per point");
    if (!side.laplacian.empty() && static_cast<int>(side.laplacian.size()) != n)
      throw InputError(std::string("MatchStereo: ") + which + " Laplacian signs must be one per point");
  } else if (static_cast<int>(side.patches.size()) != n) {
    throw InputError(std::string("MatchStereo: ") + which + " patches must be one per point");
  }
}

}  // namespace

StereoGeometry StereoGeometry::Rectified() { return StereoGeometry(); }

StereoGeometry StereoGeometry::FromCalibration(const PinholeCamera& left, const PinholeCamera& right,
                                               const Rigid3d& right_from_left) {
  const Eigen::Matrix3d rotation = right_from_left.rotation.toRotationMatrix();
  const Eigen::Vector3d& t = right_from_left.translation;
  Eigen::Matrix3d t_cross;
  t_cross << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  StereoGeometry g;
  g.rectified = false;
  // Hartley & Zisserman Eq. 9.2 with the essential matrix E = [t]x R (Eq. 9.8).
  g.fundamental = right.K().inverse().transpose() * t_cross * rotation * left.K().inverse();
  return g;
}

StereoGeometry::Line StereoGeometry::EpipolarLine(const cv::Point2f& l) const {
  Line line;
  line.left_y = l.y;
  if (rectified) return line;
  line.coefficients = fundamental * Eigen::Vector3d(l.x, l.y, 1.0);
  line.norm = std::hypot(line.coefficients.x(), line.coefficients.y());
  return line;
}

double StereoGeometry::Distance(const Line& line, const cv::Point2f& r) const {
  if (rectified) return std::abs(static_cast<double>(line.left_y) - r.y);
  if (!(line.norm > 0.0)) return std::numeric_limits<double>::infinity();
  return std::abs(line.coefficients.dot(Eigen::Vector3d(r.x, r.y, 1.0))) / line.norm;
}

double StereoGeometry::EpipolarDistance(const cv::Point2f& l, const cv::Point2f& r) const {
  return Distance(EpipolarLine(l), r);
}

bool StereoMatchOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!(epipolar_band > 0.0)) return fail("stereo.epipolar_band must be > 0");
  if (!(max_disparity > min_disparity)) return fail("stereo.max_disparity must exceed stereo.min_disparity");
  if (!(ratio > 0.0)) return fail("stereo.ratio must be > 0");
  if (!(max_descriptor_distance > 0.0)) return fail("stereo.max_descriptor_distance must be > 0");
  if (!(max_mean_zmssd > 0.0)) return fail("stereo.max_mean_zmssd must be > 0");
  return true;
}

std::vector<StereoMatch> MatchStereo(const StereoSide& left, const StereoSide& right, const StereoGeometry& geometry,
                                     const StereoMatchOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw InputError("stereo options: " + error);
  CheckSide(left, options.cost, "left");
  CheckSide(right, options.cost, "right");
  std::vector<StereoMatch> best_for_left;
  if (left.points.empty() || right.points.empty()) return best_for_left;
  if (options.cost == StereoCost::kDescriptor && left.descriptors.cols != right.descriptors.cols)
    throw InputError("MatchStereo: left and right descriptor lengths differ");

  // Right points by row, so a rectified search visits only the band's rows.
  std::vector<int> by_y(right.points.size());
  std::iota(by_y.begin(), by_y.end(), 0);
  std::stable_sort(by_y.begin(), by_y.end(), [&](int a, int b) { return right.points[a].y < right.points[b].y; });
  const bool use_laplacian = options.laplacian && !left.laplacian.empty() && !right.laplacian.empty();

  for (int li = 0; li < static_cast<int>(left.points.size()); ++li) {
    const cv::Point2f& pl = left.points[li];
    size_t begin = 0, end = by_y.size();
    if (geometry.rectified) {
      const float lo = static_cast<float>(pl.y - options.epipolar_band);
      const float hi = static_cast<float>(pl.y + options.epipolar_band);
      begin = std::lower_bound(by_y.begin(), by_y.end(), lo,
                               [&](int i, float v) { return right.points[i].y < v; }) - by_y.begin();
      end = std::upper_bound(by_y.begin(), by_y.end(), hi,
                             [&](float v, int i) { return v < right.points[i].y; }) - by_y.begin();
    }
    float c1 = kInf, c2 = kInf;
    int best = -1;
    float best_line = 0.f;
    const StereoGeometry::Line epipolar = geometry.EpipolarLine(pl);  // once per left point
    if (!geometry.rectified) EpipolarRows(epipolar, pl, options, right, by_y, &begin, &end);
    for (size_t k = begin; k < end; ++k) {
      const int ri = by_y[k];
      const cv::Point2f& pr = right.points[ri];
      const double disparity = static_cast<double>(pl.x) - pr.x;
      if (geometry.rectified) {
        if (disparity < options.min_disparity || disparity > options.max_disparity) continue;
      } else if (std::abs(disparity) > options.max_disparity) {
        continue;
      }
      const double line = geometry.Distance(epipolar, pr);
      if (!(line <= options.epipolar_band)) continue;
      float cost;
      if (options.cost == StereoCost::kDescriptor) {
        if (use_laplacian && left.laplacian[li] != right.laplacian[ri]) continue;
        cost = DescriptorDistance(left.descriptors, li, right.descriptors, ri);
      } else {
        if (left.patches[li].empty() || right.patches[ri].empty() ||
            left.patches[li].size != right.patches[ri].size)
          continue;
        cost = Zmssd(left.patches[li], right.patches[ri]);
      }
      if (cost < c1) {
        c2 = c1;
        c1 = cost;
        best = ri;
        best_line = static_cast<float>(line);
      } else if (cost < c2) {
        c2 = cost;
      }
    }
    if (best < 0) continue;
    if (options.cost == StereoCost::kDescriptor) {
      if (c1 > options.max_descriptor_distance) continue;
      if (options.ratio < 1.0 && std::isfinite(c2) && !(c1 < options.ratio * c2)) continue;
    } else {
      const int n = left.patches[li].size;
      if (c1 > options.max_mean_zmssd * n * n) continue;
    }
    best_for_left.push_back({li, best, c1, pl.x - right.points[best].x, best_line});
  }
  // A right point claimed by several left points goes to the lowest cost (ties: lowest left).
  std::vector<int> owner(right.points.size(), -1);
  for (size_t m = 0; m < best_for_left.size(); ++m) {
    int& o = owner[best_for_left[m].right];
    if (o < 0 || best_for_left[m].cost < best_for_left[o].cost) o = static_cast<int>(m);
  }
  std::vector<StereoMatch> matches;
  for (size_t m = 0; m < best_for_left.size(); ++m)
    if (owner[best_for_left[m].right] == static_cast<int>(m)) matches.push_back(best_for_left[m]);
  return matches;
}

std::vector<cv::Point2f> UndistortPixels(const std::vector<cv::Point2f>& pixels, const PinholeCamera& camera) {
  std::vector<cv::Point2f> out;
  out.reserve(pixels.size());
  for (const cv::Point2f& p : pixels) {
    const Eigen::Vector2d ideal = camera.NormalizedToPixelIdeal(camera.PixelToNormalized(Eigen::Vector2d(p.x, p.y)));
    out.emplace_back(static_cast<float>(ideal.x()), static_cast<float>(ideal.y()));
  }
  return out;
}

}  // namespace vismap::features
