// The synthetic wheel odometry against ground truth: exact without errors, and off by what
// the error model predicts with them (a scale bias per wheel turns the heading by
// ds (e_r - e_l) / W per metre; random walk and white noise add a spread we bound at 4 sigma).
#include <cmath>

#include <gtest/gtest.h>

#include "datasets/synth/synth.h"
#include "tests/datasets_synth_fixture.h"

namespace vismap::synth {
namespace {

struct Drift {
  double max_position_error = 0, final_heading_error = 0, predicted_heading = 0, heading_sigma = 0, length = 0;
};

// Integrates the model's odometry and compares it with the trajectory, sample by sample.
Drift Compare(const Trajectory& trajectory, const OdometryErrorModel& model, uint64_t seed) {
  const std::vector<OdometryRow> rows = SimulateOdometry(trajectory, model, 0.0, seed);
  const PlanarPose start = trajectory.Planar(0.0);
  Drift d;
  PlanarPose previous = start;
  double theta_unwrapped = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const PlanarPose gt = trajectory.Planar(rows[i].t);
    // Odometry frame = the robot at t = 0: into the world.
    const double c = std::cos(start.theta), s = std::sin(start.theta);
    const Eigen::Vector2d p(start.x + c * rows[i].x - s * rows[i].y, start.y + s * rows[i].x + c * rows[i].y);
    d.max_position_error = std::max(d.max_position_error, (p - Eigen::Vector2d(gt.x, gt.y)).norm());
    if (i > 0) {
      theta_unwrapped += WrapAngle(rows[i].theta - rows[i - 1].theta);
      const double ds = std::hypot(gt.x - previous.x, gt.y - previous.y), dtheta = gt.theta - previous.theta;
      d.length += ds;
      d.predicted_heading += ds * (model.scale_right - model.scale_left) / model.wheel_base_m +
                             dtheta * (model.scale_right + model.scale_left) / 2;
    }
    previous = gt;
  }
  d.final_heading_error = theta_unwrapped - (previous.theta - start.theta);
  const double white = model.noise_per_sqrt_m * std::sqrt(2 * d.length) / model.wheel_base_m;
  const double walk = model.scale_walk_per_sqrt_m * std::sqrt(2.0 * std::pow(d.length, 3) / 3) / model.wheel_base_m;
  d.heading_sigma = std::hypot(white, walk);
  return d;
}

TEST(SynthOdometry, ExactWithoutErrorsOverTheWholeIcgRun) {
  const Trajectory trajectory(PresetConfig("icg").motion, 11);
  ASSERT_GT(trajectory.length(), 260.0);
  const Drift d = Compare(trajectory, OdometryErrorModel().Scaled(0.0), 1);
  std::printf("icg %.1f m, exact model: max position error %.4f m, heading %.5f rad\n", d.length, d.max_position_error, d.final_heading_error);
  EXPECT_LT(d.max_position_error, 0.005);
  EXPECT_LT(std::abs(d.final_heading_error), 1e-3);
}

TEST(SynthOdometry, ScaleBiasesTurnTheHeadingAsPredicted) {
  const Trajectory trajectory(PresetConfig("icg").motion, 11);
  OdometryErrorModel model;
  model.noise_per_sqrt_m = model.scale_walk_per_sqrt_m = 0.0;
  const Drift d = Compare(trajectory, model, 1);
  std::printf("biases only: heading error %.4f rad, predicted %.4f rad\n", d.final_heading_error, d.predicted_heading);
  EXPECT_GT(std::abs(d.predicted_heading), 0.3);  // the drift is real: 0.002 rad/m over 270 m
  EXPECT_NEAR(d.final_heading_error, d.predicted_heading, 0.01 * std::abs(d.predicted_heading) + 1e-3);
}

TEST(SynthOdometry, FullModelStaysWithinItsPredictedSpread) {
  const Trajectory trajectory(PresetConfig("icg").motion, 11);
  for (uint64_t seed : {1, 2, 3}) {
    const Drift d = Compare(trajectory, OdometryErrorModel(), seed);
    std::printf("seed %d: heading error %.4f rad, predicted %.4f +- %.4f rad, max position error %.2f m\n",
                static_cast<int>(seed), d.final_heading_error, d.predicted_heading, d.heading_sigma, d.max_position_error);
    EXPECT_NEAR(d.final_heading_error, d.predicted_heading, 4 * d.heading_sigma);
    // A heading error h over the run moves positions by at most about h * L; the bias part
    // grows linearly, so half of it on average.
    EXPECT_LT(d.max_position_error, d.length * (std::abs(d.predicted_heading) + 4 * d.heading_sigma));
  }
}

// The odometry the reader hands over (from the written -ODOMETRY_XYT file) stays within the
// model's bound of the written ground truth over the fixture's 12 s.
TEST(SynthOdometry, WrittenOdometryMatchesGroundTruthFile) {
  const Fixture& f = Written();
  const auto& odometry = f.dataset->odometry();
  ASSERT_GT(odometry.size(), 200u);
  TextTableOptions options;
  options.columns = {4};
  const TextTable gt = ReadTextTable(f.dataset->ground_truth_path(), options);
  const Scene scene = BuildScene(f.config);
  const PlanarPose start = scene.trajectory->Planar(0.0);
  int compared = 0;
  double worst = 0, length = 0, turn = 0;
  for (size_t i = 1; i < gt.rows.size(); ++i) {
    length += std::hypot(gt.rows[i][1] - gt.rows[i - 1][1], gt.rows[i][2] - gt.rows[i - 1][2]);
    turn += std::abs(WrapAngle(gt.rows[i][3] - gt.rows[i - 1][3]));
  }
  const OdometryErrorModel m = f.config.odometry.Scaled(f.config.odometry_noise_scale);
  const double heading = length * std::abs(m.scale_right - m.scale_left) / m.wheel_base_m + turn * (m.scale_right + m.scale_left) / 2;
  const double sigma = std::hypot(m.noise_per_sqrt_m * std::sqrt(2 * length), m.scale_walk_per_sqrt_m * std::sqrt(2 * std::pow(length, 3) / 3)) / m.wheel_base_m;
  const double bound = length * ((m.scale_right + m.scale_left) / 2 + heading + 4 * sigma);
  for (const auto& row : gt.rows) {
    const OdometrySample o = InterpolateOdometry(odometry, row[0]);
    const double c = std::cos(start.theta), s = std::sin(start.theta);
    const Eigen::Vector2d p(start.x + c * o.x - s * o.y, start.y + s * o.x + c * o.y);
    worst = std::max(worst, (p - Eigen::Vector2d(row[1], row[2])).norm());
    ++compared;
  }
  ASSERT_GT(compared, 50);
  std::printf("written odometry vs -GT-extended: %d samples over %.1f m, worst %.3f m, model bound %.3f m\n", compared, length, worst, bound);
  EXPECT_LT(worst, bound);
  EXPECT_GT(worst, 1e-4);  // the errors are there
}

}  // namespace
}  // namespace vismap::synth
