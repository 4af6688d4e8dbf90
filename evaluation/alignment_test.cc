#include "evaluation/alignment.h"

#include <random>

#include <gtest/gtest.h>

#include "evaluation/evaluate.h"
#include "evaluation/test_util.h"
#include "pipeline/core/errors.h"

namespace vismap {
namespace {

Sim3d RandomSim3(std::mt19937* rng, bool with_scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(*rng), n(*rng), n(*rng)).normalized();
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), scale(0.2, 5.0);
  return Sim3d(with_scale ? scale(*rng) : 1.0, Eigen::Quaterniond(Eigen::AngleAxisd(angle(*rng), axis)),
               Eigen::Vector3d(n(*rng), n(*rng), n(*rng)) * 50.0);
}

// A trajectory moved by a random SE(3)/Sim(3) is aligned back to ATE < 1e-9, and the
// transform found is the inverse of the one applied.
TEST(Alignment, RandomSe3AndSim3AreRecovered) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const bool with_scale = trial % 2 == 1;
    const Trajectory gt = testing::Path3d(500, 10.0, 100 + trial);
    const Sim3d moved_from_gt = RandomSim3(&rng, with_scale);
    Trajectory est = gt;
    for (auto& s : est.samples) {
      s.position = moved_from_gt * s.position;
      s.rotation = moved_from_gt.rotation * s.rotation;
    }
    EvaluateOptions o;
    o.align = with_scale ? AlignmentMode::kSim3 : AlignmentMode::kSe3;
    const EvaluationResult r = Evaluate(est, gt, o);
    EXPECT_LT(r.ate.max, 1e-9) << "trial " << trial;
    const Sim3d expected = moved_from_gt.Inverse();
    EXPECT_NEAR(r.gt_from_est.scale, expected.scale, 1e-10);
    EXPECT_LT((r.gt_from_est.ToMatrix() - expected.ToMatrix()).norm(), 1e-8);
    EXPECT_EQ(r.association.matches.size(), 500u);
  }
}

TEST(Alignment, Se2RecoversPlanarMotionAndKeepsHeadingsConsistent) {
  const Trajectory gt = testing::PlanarPath(600, 5.0);
  Trajectory est = gt;
  const double phi = 1.2;
  const Eigen::Vector3d shift(3.0, -7.0, 0.0);
  for (auto& s : est.samples) {
    s.position = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()) * s.position + shift;
    s.heading += phi;
    s.rotation = HeadingRotation(s.heading);
  }
  EvaluateOptions o;
  o.align = AlignmentMode::kSe2;
  const EvaluationResult r = Evaluate(est, gt, o);
  EXPECT_LT(r.ate.max, 1e-9);
  EXPECT_NEAR(r.gt_from_est.scale, 1.0, 0.0);
  for (const Match& m : r.association.matches) EXPECT_NEAR(m.est.heading, m.gt.heading, 1e-9);
}

// A mirrored point set is not a rotation: the determinant correction (Umeyama Eq. 43) keeps R proper.
TEST(Alignment, NeverReturnsAReflection) {
  std::vector<Eigen::Vector3d> model, data;
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    model.emplace_back(n(rng), n(rng), n(rng));
    data.emplace_back(-model.back().x(), model.back().y(), model.back().z());
  }
  const Sim3d t = AlignPoints(model, data, AlignmentMode::kSe3);
  EXPECT_NEAR(t.rotation.toRotationMatrix().determinant(), 1.0, 1e-12);
}

TEST(Alignment, NeedsThreePoints) {
  std::vector<Eigen::Vector3d> two = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
  EXPECT_THROW(AlignPoints(two, two, AlignmentMode::kSe3), InputError);
  EXPECT_THROW(ParseAlignmentMode("affine"), InputError);
}

// Gaussian noise of known sigma on every coordinate gives RMSE = sigma * sqrt(dims) within
// the statistical tolerance of N samples (the alignment absorbs only 3-7 of ~10^4 dofs).
TEST(Alignment, GaussianNoiseGivesExpectedRmse) {
  const double sigma = 0.05;
  const int n = 20000;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, sigma);
  const Trajectory gt3 = testing::Path3d(n, 10.0, 9);
  Trajectory est3 = gt3;
  for (auto& s : est3.samples) s.position += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  EvaluateOptions o;
  o.align = AlignmentMode::kSe3;
  const double rmse3 = Evaluate(est3, gt3, o).ate.rmse;
  // Var of the mean of squared errors: RMSE relative sd ~ 1/sqrt(2 * 3 * N) ~ 0.3 %; allow 4 sd.
  EXPECT_NEAR(rmse3, sigma * std::sqrt(3.0), sigma * std::sqrt(3.0) * 4.0 / std::sqrt(6.0 * n));

  const Trajectory gt2 = testing::PlanarPath(n, 10.0);
  Trajectory est2 = gt2;
  for (auto& s : est2.samples) s.position += Eigen::Vector3d(noise(rng), noise(rng), 0.0);
  o.align = AlignmentMode::kSe2;
  const EvaluationResult r2 = Evaluate(est2, gt2, o);
  EXPECT_NEAR(r2.ate.rmse, sigma * std::sqrt(2.0), sigma * std::sqrt(2.0) * 4.0 / std::sqrt(4.0 * n));
  // The error norm of 2-D Gaussian noise is Rayleigh: mean = sigma * sqrt(pi / 2).
  EXPECT_NEAR(r2.ate.mean, sigma * std::sqrt(M_PI / 2.0), 0.01 * sigma * std::sqrt(M_PI / 2.0) * 4.0);
}

}  // namespace
}  // namespace vismap
