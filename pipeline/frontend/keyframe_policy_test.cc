#include "pipeline/frontend/keyframe_policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace vismap::frontend {
namespace {

TEST(KeyframePolicy, HullOfASquareWithInteriorPoints) {
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {10, 0}, {10, 10}, {0, 10}, {5, 5}, {2, 7}, {10, 5}};
  const std::vector<Eigen::Vector2d> hull = ConvexHull(pts);
  EXPECT_EQ(hull.size(), 4u);  // collinear (10, 5) and interior points dropped
  EXPECT_DOUBLE_EQ(PolygonArea(hull), 100.0);
  EXPECT_TRUE(InsideConvexPolygon(hull, {5, 5}));
  EXPECT_TRUE(InsideConvexPolygon(hull, {10, 5}));  // boundary counts as inside
  EXPECT_FALSE(InsideConvexPolygon(hull, {10.1, 5}));
  EXPECT_EQ(ConvexHull({{1, 1}, {1, 1}}).size(), 1u);
}

TEST(KeyframePolicy, HullOfRegularPolygonAmongInteriorPoints) {
  // 37 vertices of a regular polygon (radius 100), shuffled with 2000 points strictly inside:
  // the hull is the polygon, area N/2 r^2 sin(2 pi / N).
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 37;
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i)
    pts.emplace_back(100.0 * std::cos(2 * M_PI * i / n), 100.0 * std::sin(2 * M_PI * i / n));
  while (pts.size() < 2000 + n) {
    const Eigen::Vector2d p(u(rng), u(rng));
    if (p.norm() < 0.98) pts.push_back(100.0 * p);  // inside the polygon's inscribed circle
  }
  std::shuffle(pts.begin(), pts.end(), rng);
  const std::vector<Eigen::Vector2d> hull = ConvexHull(pts);
  EXPECT_EQ(static_cast<int>(hull.size()), n);
  EXPECT_NEAR(PolygonArea(hull), 0.5 * n * 1e4 * std::sin(2 * M_PI / n), 1e-8);
}

std::vector<Eigen::Vector2d> Grid(double x0, double y0, double x1, double y1, int n) {
  std::vector<Eigen::Vector2d> g;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) g.emplace_back(x0 + (x1 - x0) * i / (n - 1), y0 + (y1 - y0) * j / (n - 1));
  return g;
}

TEST(KeyframePolicy, ExploresWhenFoundPointsCoverLittleAndKeypointsLieOutside) {
  const KeyframePolicyOptions o;
  const std::vector<Eigen::Vector2d> keypoints = Grid(0, 0, 639, 479, 20);  // 400 over the image
  // Found points cover the left third (38 %, like Fig. 5.3): exploration, keyframe.
  const KeyframeDecision explore = DecideKeyframe(Grid(0, 0, 245, 479, 5), keypoints, 640, 480, 0.15, 0.0, o);
  EXPECT_EQ(explore.state, RobotState::kExploration);
  EXPECT_TRUE(explore.add);
  EXPECT_NEAR(explore.hull_fraction, 246.0 * 480.0 / (640.0 * 480.0), 0.01);
  EXPECT_GT(explore.keypoints_outside, 200);
  // Same view, but the robot has hardly moved since the nearest keyframe ...
  EXPECT_FALSE(DecideKeyframe(Grid(0, 0, 245, 479, 5), keypoints, 640, 480, 0.02, 1.0, o).add);
  // ... unless it turned on the spot.
  EXPECT_TRUE(DecideKeyframe(Grid(0, 0, 245, 479, 5), keypoints, 640, 480, 0.02, 6.0, o).add);
  // Found points cover most of the image: navigation, a keyframe only after 0.40 m.
  const KeyframeDecision nav = DecideKeyframe(Grid(20, 20, 620, 460, 5), keypoints, 640, 480, 0.3, 0.0, o);
  EXPECT_EQ(nav.state, RobotState::kNavigation);
  EXPECT_FALSE(nav.add);
  EXPECT_TRUE(DecideKeyframe(Grid(20, 20, 620, 460, 5), keypoints, 640, 480, 0.41, 0.0, o).add);
  // Small hull but too few keypoints outside (a blank wall): navigation.
  const std::vector<Eigen::Vector2d> few = Grid(0, 0, 200, 200, 9);
  EXPECT_EQ(DecideKeyframe(Grid(0, 0, 245, 479, 5), few, 640, 480, 0.2, 0.0, o).state, RobotState::kNavigation);
}

TEST(KeyframePolicy, NavigationRotationRuleOnlyWhenSet) {
  KeyframePolicyOptions o;
  const std::vector<Eigen::Vector2d> keypoints = Grid(0, 0, 639, 479, 20);
  const std::vector<Eigen::Vector2d> spread = Grid(20, 20, 620, 460, 5);  // navigation
  // The thesis's rule: a turn of 40 degrees over 0.1 m adds nothing in navigation.
  EXPECT_FALSE(DecideKeyframe(spread, keypoints, 640, 480, 0.1, 40.0, o).add);
  o.navigation_rotation_deg = 15.0;
  EXPECT_FALSE(DecideKeyframe(spread, keypoints, 640, 480, 0.1, 14.9, o).add);
  const KeyframeDecision turned = DecideKeyframe(spread, keypoints, 640, 480, 0.1, 15.0, o);
  EXPECT_EQ(turned.state, RobotState::kNavigation);
  EXPECT_TRUE(turned.add);
  std::string error;
  o.navigation_rotation_deg = -1.0;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("navigation_rotation_deg"), std::string::npos);
}

}  // namespace
}  // namespace vismap::frontend
