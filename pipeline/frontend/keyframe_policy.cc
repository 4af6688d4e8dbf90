#include "pipeline/frontend/keyframe_policy.h"

#include <algorithm>
#include <cmath>

namespace vismap::frontend {

namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {  // lower chain
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

double PolygonArea(const std::vector<Eigen::Vector2d>& poly) {
  double twice = 0.0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(twice);
}

bool InsideConvexPolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  if (poly.size() < 3) return false;
  for (size_t i = 0; i < poly.size(); ++i) {
    if (Cross(poly[i], poly[(i + 1) % poly.size()], p) < 0.0) return false;
  }
  return true;
}

bool KeyframePolicyOptions::Check(std::string* error) const {
  if (!(max_hull_fraction > 0.0 && max_hull_fraction <= 1.0)) {
    *error = "keyframe policy: max_hull_fraction must be in (0, 1]";
    return false;
  }
  if (min_keypoints_outside < 0 || !(navigation_distance_m > 0.0) || !(min_exploration_distance_m >= 0.0) ||
      !(min_exploration_rotation_deg >= 0.0) || !(navigation_rotation_deg >= 0.0)) {
    *error =
        "keyframe policy: min_keypoints_outside >= 0, navigation_distance_m > 0, min_exploration_distance_m "
        ">= 0, navigation_rotation_deg >= 0";
    return false;
  }
  return true;
}

bool NavigationKeyframeDue(double distance_m, double rotation_deg, const KeyframePolicyOptions& options) {
  return distance_m >= options.navigation_distance_m ||
         (options.navigation_rotation_deg > 0.0 && rotation_deg >= options.navigation_rotation_deg);
}

KeyframeDecision DecideKeyframe(const std::vector<Eigen::Vector2d>& found_pixels,
                                const std::vector<Eigen::Vector2d>& keypoints, int width, int height,
                                double distance_m, double rotation_deg, const KeyframePolicyOptions& options) {
  KeyframeDecision d;
  const std::vector<Eigen::Vector2d> hull = ConvexHull(found_pixels);
  d.hull_fraction = PolygonArea(hull) / (static_cast<double>(width) * height);
  for (const Eigen::Vector2d& k : keypoints) d.keypoints_outside += !InsideConvexPolygon(hull, k);
  if (d.hull_fraction < options.max_hull_fraction && d.keypoints_outside >= options.min_keypoints_outside) {
    d.state = RobotState::kExploration;
    d.add = distance_m >= options.min_exploration_distance_m || rotation_deg >= options.min_exploration_rotation_deg;
  } else {
    d.state = RobotState::kNavigation;
    d.add = NavigationKeyframeDue(distance_m, rotation_deg, options);
  }
  return d;
}

}  // namespace vismap::frontend
