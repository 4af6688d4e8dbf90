// Stereo matching on rendered synthetic pairs (issue 4, "What must be shown"): the `tiny`
// preset's distorted, slightly verged rig, rendered through the renderer API with the noise,
// exposure and blur of the written dataset. The renderer casts exact rays into a world of
// vertical walls and horizontal floor/ceiling, so the truth is computed here from the same
// world: the left pixel's ray (the written Bouguet calibration) meets the floor plan at a 3-D
// point, which is projected into the right camera when the right camera sees it (no wall in
// between). A match is within 1 px / an outlier when the matched right point is <= 1 px /
// > 3 px from that true right pixel, in the distorted right image.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "datasets/synth/synth.h"
#include "pipeline/features/stereo_eval.h"

namespace vismap::features {
namespace {

// First intersection of the ray origin + t direction (t > 0) with a wall, the floor (z = 0)
// or the ceiling (z = wall height); the origin must be in free space.
std::optional<Eigen::Vector3d> FirstHit(const synth::World& world, const Eigen::Vector3d& origin,
                                        const Eigen::Vector3d& direction) {
  double t = std::numeric_limits<double>::infinity();
  if (direction.z() < 0) t = -origin.z() / direction.z();
  if (direction.z() > 0) t = (world.wall_height - origin.z()) / direction.z();
  const Eigen::Vector2d horizontal(direction.x(), direction.y());
  if (horizontal.squaredNorm() > 1e-18) {
    const int w = world.plan.Cast(origin.head<2>(), horizontal);
    if (w >= 0) {
      const synth::WallSegment& wall = world.plan.walls()[w];
      // Walls span floor to ceiling: the ray meets the wall unless the floor or ceiling comes first.
      const double t_wall = wall.axis == 0 ? (wall.coord - origin.x()) / direction.x()
                                           : (wall.coord - origin.y()) / direction.y();
      t = std::min(t, t_wall);
    }
  }
  if (!std::isfinite(t) || t <= 0) return std::nullopt;
  return origin + t * direction;
}

// The true right pixel of a left pixel at world_from_left, or nothing when the right camera
// does not see that surface point.
std::optional<cv::Point2d> TrueRightPixel(const synth::World& world, const StereoCalibration& c,
                                          const Rigid3d& world_from_left, const cv::Point2d& left_pixel) {
  const Eigen::Vector2d n = c.left.PixelToNormalized(Eigen::Vector2d(left_pixel.x, left_pixel.y));
  const std::optional<Eigen::Vector3d> point_in_world = FirstHit(
      world, world_from_left.translation, world_from_left.rotation * Eigen::Vector3d(n.x(), n.y(), 1.0));
  if (!point_in_world) return std::nullopt;
  const Rigid3d world_from_right = world_from_left * c.right_from_left.Inverse();
  const Eigen::Vector3d right_centre = world_from_right.translation;
  const std::optional<Eigen::Vector3d> seen = FirstHit(world, right_centre, *point_in_world - right_centre);
  if (!seen || (*seen - *point_in_world).norm() > 1e-4 * (1.0 + (*point_in_world - right_centre).norm()))
    return std::nullopt;  // a wall stands between the right camera and the point
  const Eigen::Vector3d point_in_right = world_from_right.Inverse() * *point_in_world;
  if (point_in_right.z() < 0.05) return std::nullopt;
  const Eigen::Vector2d pixel = c.right.Project(point_in_right);
  if (!c.right.InImage(pixel)) return std::nullopt;
  return cv::Point2d(pixel.x(), pixel.y());
}

struct Totals {
  int pairs = 0;
  int left_keypoints = 0, left_corners = 0;
  TruthStereoFigures surf, patch;
  double surf_median_sum = 0, patch_median_sum = 0;
};

void Add(const TruthStereoFigures& f, TruthStereoFigures* total) {
  total->matches += f.matches;
  total->with_truth += f.with_truth;
  total->within_1px += f.within_1px;
  total->outliers += f.outliers;
}

// Ten pairs spread over the first 80 frames of `tiny` (seed 1): both straight corridors and
// the first corner.
const Totals& Measured() {
  static const Totals totals = [] {
    synth::SynthConfig config = synth::PresetConfig("tiny");
    config.seed = 1;
    const synth::Scene scene = synth::BuildScene(config);
    const StereoCalibration& c = scene.calibration;
    const synth::CameraRays left_rays(c.left), right_rays(c.right);
    const Rigid3d left_from_right = c.right_from_left.Inverse();
    CalibratedStereoEvalOptions options;
    Totals t;
    for (int k = 0; k < 80; k += 8) {
      const double seconds = synth::FrameTimeUs(config, k) * 1e-6;
      const Rigid3d world_from_left = synth::WorldFromLeft(scene, seconds);
      const cv::Mat left =
          synth::Render(*scene.world, left_rays, world_from_left, synth::FrameRenderOptions(scene, k, false));
      const cv::Mat right = synth::Render(*scene.world, right_rays, world_from_left * left_from_right,
                                          synth::FrameRenderOptions(scene, k, true));
      const CalibratedStereoEval e = EvaluateCalibratedStereo(
          left, right, c.left, c.right, c.right_from_left,
          [&](const cv::Point2d& p) { return TrueRightPixel(*scene.world, c, world_from_left, p); }, options);
      ++t.pairs;
      t.left_keypoints += e.left_keypoints;
      t.left_corners += e.left_corners;
      Add(e.surf, &t.surf);
      Add(e.patch, &t.patch);
      t.surf_median_sum += e.surf.median_error;
      t.patch_median_sum += e.patch.median_error;
      std::printf(
          "frame %2d: SURF %3d matches (%3d with truth, %3d <= 1 px, %2d > 3 px, median %.2f px); "
          "patch %3d (%3d, %3d, %2d, median %.2f px)\n",
          k, e.surf.matches, e.surf.with_truth, e.surf.within_1px, e.surf.outliers, e.surf.median_error,
          e.patch.matches, e.patch.with_truth, e.patch.within_1px, e.patch.outliers, e.patch.median_error);
    }
    std::printf("%d pairs, %d SURF keypoints and %d corners in the left images\n", t.pairs, t.left_keypoints,
                t.left_corners);
    for (const auto& [name, f] : {std::pair<const char*, const TruthStereoFigures&>("SURF", t.surf),
                                  std::pair<const char*, const TruthStereoFigures&>("patch", t.patch)})
      std::printf("%s: %d matches (%.1f / pair), %d with truth: %.3f within 1 px, %.3f outliers (> 3 px)\n",
                  name, f.matches, double(f.matches) / t.pairs, f.with_truth,
                  double(f.within_1px) / f.with_truth, double(f.outliers) / f.with_truth);
    return t;
  }();
  return totals;
}

TEST(SynthStereo, TruthOfTheRendererIsConsistent) {
  // The truth itself: the true right pixel of a left pixel, mapped back with the same
  // construction from the right camera, lands on the left pixel again (both rays meet the
  // same surface point), and points straight ahead are seen by both cameras.
  synth::SynthConfig config = synth::PresetConfig("tiny");
  config.seed = 1;
  const synth::Scene scene = synth::BuildScene(config);
  const StereoCalibration& c = scene.calibration;
  const Rigid3d world_from_left = synth::WorldFromLeft(scene, 0.0);
  StereoCalibration swapped;
  swapped.left = c.right;
  swapped.right = c.left;
  swapped.right_from_left = c.right_from_left.Inverse();
  int seen = 0;
  for (int v = 20; v < c.left.height; v += 40)
    for (int u = 20; u < c.left.width; u += 40) {
      const std::optional<cv::Point2d> r =
          TrueRightPixel(*scene.world, c, world_from_left, cv::Point2d(u, v));
      if (!r) continue;
      ++seen;
      const std::optional<cv::Point2d> back =
          TrueRightPixel(*scene.world, swapped, world_from_left * c.right_from_left.Inverse(), *r);
      ASSERT_TRUE(back.has_value()) << u << ", " << v;
      EXPECT_NEAR(back->x, u, 1e-3) << u << ", " << v;
      EXPECT_NEAR(back->y, v, 1e-3) << u << ", " << v;
    }
  EXPECT_GT(seen, 150);  // of 192 samples: nearly all of the view is seen by both cameras
}

TEST(SynthStereo, AWrongBaselineInTheTruthBreaksTheCheck) {
  // The measure must be able to fail: the same matches against the truth of a rig whose
  // baseline is 10 % longer (2-3 px of disparity at these depths) are rarely within 1 px.
  synth::SynthConfig config = synth::PresetConfig("tiny");
  config.seed = 1;
  const synth::Scene scene = synth::BuildScene(config);
  const StereoCalibration& c = scene.calibration;
  StereoCalibration wrong = c;
  wrong.right_from_left.translation *= 1.1;
  const Rigid3d world_from_left = synth::WorldFromLeft(scene, 0.0);
  const cv::Mat left = synth::Render(*scene.world, synth::CameraRays(c.left), world_from_left,
                                     synth::FrameRenderOptions(scene, 0, false));
  const cv::Mat right =
      synth::Render(*scene.world, synth::CameraRays(c.right), world_from_left * c.right_from_left.Inverse(),
                    synth::FrameRenderOptions(scene, 0, true));
  const CalibratedStereoEval e = EvaluateCalibratedStereo(
      left, right, c.left, c.right, c.right_from_left,
      [&](const cv::Point2d& p) { return TrueRightPixel(*scene.world, wrong, world_from_left, p); },
      CalibratedStereoEvalOptions());
  ASSERT_GT(e.surf.with_truth, 100);
  std::printf("against the 10 %% longer baseline: %.3f within 1 px\n",
              double(e.surf.within_1px) / e.surf.with_truth);
  EXPECT_LT(double(e.surf.within_1px) / e.surf.with_truth, 0.4);
}

TEST(SynthStereo, MatchesLandOnTheTrueRightPixel) {
  const Totals& t = Measured();
  ASSERT_EQ(t.pairs, 10);
  const double surf_within = double(t.surf.within_1px) / t.surf.with_truth;
  const double surf_outliers = double(t.surf.outliers) / t.surf.with_truth;
  const double patch_within = double(t.patch.within_1px) / t.patch.with_truth;
  const double patch_outliers = double(t.patch.outliers) / t.patch.with_truth;
  // Measured (docs/features.md, "Stereo matching on synthetic pairs"): SURF 2,913 matches, 82.8 %
  // within 1 px, 4.5 % outliers; patches 1,992, 88.7 %, 5.4 %. The rendering is
  // deterministic, so these margins (about the spread between single frames: SURF 76-92 %
  // within 1 px, 2-7 % outliers) guard against real regressions of the matcher, the
  // detectors or the renderer, not against noise.
  std::printf("SURF %.3f within 1 px, %.3f outliers; patch %.3f, %.3f\n", surf_within, surf_outliers,
              patch_within, patch_outliers);
  EXPECT_GT(t.surf.matches, 2400);
  EXPECT_GT(t.patch.matches, 1600);
  // Nearly every match has a truth (the rest see a point the right camera does not).
  EXPECT_GT(t.surf.with_truth, 0.98 * t.surf.matches);
  EXPECT_GT(t.patch.with_truth, 0.98 * t.patch.matches);
  EXPECT_GT(surf_within, 0.75);
  EXPECT_LT(surf_outliers, 0.08);
  EXPECT_GT(patch_within, 0.80);
  EXPECT_LT(patch_outliers, 0.09);
}

}  // namespace
}  // namespace vismap::features
