// The evaluator on the real KITTI slice's poses: read as KITTI (10 Hz, no times file), moved
// by a Sim(3), written as TUM, and evaluated back: the transform and the path are recovered.
#include <gtest/gtest.h>

#include "evaluation/eval_stage.h"
#include "evaluation/trajectory_io.h"
#include "pipeline/core/geometry.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

TEST(EvalKitti, Sim3MovedGroundTruthIsRecovered) {
  VISMAP_REAL_DATA(poses, "kitti/sequences/01_frames_000000-000050/poses.txt");
  const Trajectory gt = ReadTrajectory(poses, {"kitti", "", 10.0});
  ASSERT_EQ(gt.size(), 51u);
  const Sim3d moved_from_gt(0.9, Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized())),
                            Eigen::Vector3d(10, -4, 2));
  Trajectory est = gt;
  for (auto& s : est.samples) {
    s.position = moved_from_gt * s.position;
    s.rotation = moved_from_gt.rotation * s.rotation;
  }
  const std::string dir = testing::ScratchDir("eval_kitti");
  WriteTum(dir + "/est.tum", est);
  EvalOptions o;
  o.est_format = "tum";
  o.gt_format = "kitti";
  o.align = "sim3";
  o.rpe_lengths = {10.0, 20.0};
  const Json m = RunEval(dir + "/est.tum", poses, o, dir + "/eval");
  EXPECT_EQ(m["matched"].get<int>(), 51);
  EXPECT_LT(m["ate"]["max"].get<double>(), 1e-6);  // TUM carries 9 decimals
  EXPECT_NEAR(m["alignment"]["scale"].get<double>(), 1.0 / 0.9, 1e-7);
  // The slice is ~52 m long (datasets/README.md).
  EXPECT_NEAR(m["length"]["gt"].get<double>(), 52.0, 3.0);
  EXPECT_NEAR(m["length"]["est"].get<double>(), m["length"]["gt"].get<double>(), 1e-5);
  EXPECT_LT(m["rpe"]["per_distance"]["trans_pct"].get<double>(), 1e-5);
  // SE(3) cannot absorb the scale: the error is then of the order of 10 % of the path.
  o.align = "se3";
  const Json se3 = RunEval(dir + "/est.tum", poses, o, dir + "/eval_se3");
  EXPECT_GT(se3["ate"]["rmse"].get<double>(), 0.5);
}

}  // namespace
}  // namespace vismap
