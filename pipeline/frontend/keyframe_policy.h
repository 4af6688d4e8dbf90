// The exploration / navigation decision of §5.3 (Fig. 5.3): when the convex hull of the map
// points found in the current image covers less than 40 % of it and enough keypoints lie
// outside the hull, the robot explores and the frame becomes a keyframe; otherwise it
// navigates in mapped space and a keyframe is added only after a distance (about 0.40 m,
// §4.1) from the nearest keyframe.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vismap::frontend {

// Andrew's monotone chain; counter-clockwise in image coordinates, no repeated last vertex.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points);
double PolygonArea(const std::vector<Eigen::Vector2d>& polygon);
// Inside or on the boundary of a convex polygon from ConvexHull.
bool InsideConvexPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

struct KeyframePolicyOptions {
  double max_hull_fraction = 0.40;      // exploration when the found points cover less
  int min_keypoints_outside = 100;      // ... and at least this many keypoints lie outside
  double navigation_distance_m = 0.40;  // otherwise a keyframe after this distance
  // Exploration still needs this much motion, so a robot standing still in front of a
  // sparsely mapped view does not add a keyframe per frame (our addition; the thesis is silent).
  double min_exploration_distance_m = 0.10;
  // ... or this much rotation from that keyframe: a robot turning on the spot sweeps new
  // space without moving (tight curves of the ICG preset).
  double min_exploration_rotation_deg = 5.0;
  // In navigation, a keyframe after this rotation too (0: the thesis's distance only). The
  // distance rule never fires while the robot turns on the spot, and the found points of a
  // sweeping view still span the image, so without it a tight 90-degree curve gets one
  // keyframe and the tracked points leave the view (our addition).
  double navigation_rotation_deg = 0.0;
  bool Check(std::string* error) const;
};

enum class RobotState { kExploration, kNavigation };

struct KeyframeDecision {
  bool add = false;
  RobotState state = RobotState::kNavigation;
  double hull_fraction = 0.0;
  int keypoints_outside = 0;
};

// found_pixels: the map points found in the current image; keypoints: all its keypoints;
// distance_m: from the current camera centre to the nearest keyframe's; rotation_deg: the
// rotation between the current camera and that keyframe.
// The navigation state's rule: a keyframe at navigation_distance_m from the nearest keyframe, or
// at navigation_rotation_deg from it (when that is > 0). DecideKeyframe's navigation branch, the
// odometry fallback's keyframes and the track stage's forecast (Tracker::KeyframeDueAt).
bool NavigationKeyframeDue(double distance_m, double rotation_deg, const KeyframePolicyOptions& options);

KeyframeDecision DecideKeyframe(const std::vector<Eigen::Vector2d>& found_pixels,
                                const std::vector<Eigen::Vector2d>& keypoints, int width, int height,
                                double distance_m, double rotation_deg, const KeyframePolicyOptions& options);

}  // namespace vismap::frontend
