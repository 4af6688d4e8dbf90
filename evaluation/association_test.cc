#include "evaluation/association.h"

#include <gtest/gtest.h>

#include "evaluation/test_util.h"

namespace vismap {
namespace {

// On motion linear in time (constant velocity and constant yaw rate), interpolation is exact.
TEST(Association, InterpolationExactOnLinearMotion) {
  Trajectory est, gt;
  est.planar = gt.planar = true;
  auto pose = [](double t) {
    PoseSample s;
    s.t = t;
    s.position = {0.5 * t - 3.0, -0.2 * t, 0.0};
    s.heading = 0.3 * t;  // runs past pi: unwrapped headings interpolate linearly
    s.rotation = HeadingRotation(s.heading);
    return s;
  };
  for (int i = 0; i <= 20; ++i) est.samples.push_back(pose(i * 1.0));
  for (int i = 0; i < 200; ++i) gt.samples.push_back(pose(-1.0 + i * 0.137));
  const Association a = Associate(est, gt, {});
  EXPECT_EQ(a.gt_in_window, 200);
  EXPECT_EQ(static_cast<int>(a.matches.size()) + a.outside_span, 200);
  for (const Match& m : a.matches) {
    EXPECT_GE(m.gt.t, 0.0);
    EXPECT_LE(m.gt.t, 20.0);
    EXPECT_LT((m.est.position - m.gt.position).norm(), 1e-12);
    EXPECT_NEAR(m.est.heading, m.gt.heading, 1e-12);
  }
}

TEST(Association, SlerpIsExactForConstantAngularVelocity) {
  Trajectory est, gt;
  auto pose = [](double t) {
    PoseSample s;
    s.t = t;
    s.position = {t, 2 * t, -t};
    s.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * t, Eigen::Vector3d(1, 2, 3).normalized()));
    return s;
  };
  for (int i = 0; i <= 10; ++i) est.samples.push_back(pose(i));
  for (int i = 0; i < 50; ++i) gt.samples.push_back(pose(0.2 * i + 0.05));
  for (const Match& m : Associate(est, gt, {}).matches)
    EXPECT_LT(m.est.rotation.angularDistance(m.gt.rotation), 1e-12);
}

TEST(Association, WindowAndMaxGap) {
  Trajectory est, gt;
  for (double t : {0.0, 1.0, 2.0, 10.0, 11.0}) {
    PoseSample s;
    s.t = t;
    est.samples.push_back(s);
  }
  for (int i = 0; i <= 110; ++i) {
    PoseSample s;
    s.t = i * 0.1;
    gt.samples.push_back(s);
  }
  AssociationOptions o;
  o.max_gap = 2.0;  // the 2 s -> 10 s hole is skipped
  const Association a = Associate(est, gt, o);
  EXPECT_EQ(a.skipped_by_gap, 79);  // 2.1 .. 9.9
  EXPECT_EQ(a.matches.size(), 111u - 79u);
  o.t_start = 0.45;
  o.t_end = 1.55;
  EXPECT_EQ(Associate(est, gt, o).matches.size(), 11u);  // 0.5 .. 1.5
}

}  // namespace
}  // namespace vismap
