#include "pipeline/frontend/relative_pose_cost.h"

#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <gtest/gtest.h>

#include <random>

namespace vismap::frontend {
namespace {

Rigid3d RandomPose(std::mt19937* rng, double angle, double distance) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Rigid3d(So3Exp(Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * angle),
                 Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * distance);
}

Vector6d RandomTangent(std::mt19937* rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi(i) = u(*rng) * scale;
  return xi;
}

Eigen::Matrix<double, 7, 1> Block(const Rigid3d& left_from_world) {
  Eigen::Matrix<double, 7, 1> b;
  b << left_from_world.rotation.coeffs(), left_from_world.translation;
  return b;
}

// A full (not diagonal) square-root information, so a transposed or mis-ordered block shows.
Matrix6d RandomSqrtInformation(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Matrix6d s = Matrix6d::Zero();
  for (int r = 0; r < 6; ++r) {
    s(r, r) = 2.0 + u(*rng);
    for (int c = r + 1; c < 6; ++c) s(r, c) = 0.3 * u(*rng);
  }
  return s;
}

Vector6d Evaluate(const ceres::CostFunction& cost, const Eigen::Matrix<double, 7, 1>& a,
                  const Eigen::Matrix<double, 7, 1>& b, double** jacobians = nullptr) {
  const double* parameters[2] = {a.data(), b.data()};
  Vector6d r;
  EXPECT_TRUE(cost.Evaluate(parameters, r.data(), jacobians));
  return r;
}

// The defining property, independent of how the cost is written: when the poses realize
// a_from_b = measured * Exp(xi), the residual is exactly sqrt_information * xi. A factor in the
// wrong frame (measured^-1 composed on the other side, or b_from_a) or with the wrong sign
// gives Ad(.) xi or -xi instead, off by the order of xi itself.
TEST(RelativePoseCost, ResidualIsTheWeightedTangentOfTheDiscrepancy) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Rigid3d b_from_world = RandomPose(&rng, 3.0, 30.0);
    const Rigid3d measured_a_from_b = RandomPose(&rng, 1.0, 2.0);
    const Vector6d xi = RandomTangent(&rng, 0.2);
    const Rigid3d a_from_world = measured_a_from_b * Rigid3d::Exp(xi) * b_from_world;
    const Matrix6d sqrt_information = RandomSqrtInformation(&rng);
    const auto cost = MakeRelativePoseCost(measured_a_from_b, sqrt_information);
    const Vector6d r = Evaluate(*cost, Block(a_from_world), Block(b_from_world));
    // Rounding only (poses of 30 m, ~50 operations): 1e-9 against residuals of ~0.1-1.
    EXPECT_LT((r - sqrt_information * xi).norm(), 1e-9) << trial;
    EXPECT_LT(
        (r - RelativePoseResidual(a_from_world, b_from_world, measured_a_from_b, sqrt_information)).norm(),
        1e-9);
    // Consistent poses: zero.
    const Rigid3d exact_a = measured_a_from_b * b_from_world;
    EXPECT_LT(Evaluate(*cost, Block(exact_a), Block(b_from_world)).norm(), 1e-9) << trial;

    // The same test catches the factors one gets wrong: the measurement inverted (b_from_a),
    // or the discrepancy taken on the other side (a_from_b * measured^-1, the world-side
    // error): both are off by at least a fraction of |xi| on these random poses.
    const auto inverted = MakeRelativePoseCost(measured_a_from_b.Inverse(), sqrt_information);
    EXPECT_GT((Evaluate(*inverted, Block(a_from_world), Block(b_from_world)) - sqrt_information * xi).norm(),
              0.05);
    const Rigid3d a_from_b = a_from_world * b_from_world.Inverse();
    const Vector6d other_side = sqrt_information * (a_from_b * measured_a_from_b.Inverse()).Log();
    EXPECT_GT((other_side - sqrt_information * xi).norm(), 1e-3) << trial;
  }
}

TEST(RelativePoseCost, PlusMinusSignAndSwappedBlocksDiffer) {
  std::mt19937 rng(9);
  const Rigid3d b_from_world = RandomPose(&rng, 3.0, 10.0);
  const Rigid3d measured = RandomPose(&rng, 0.5, 1.0);
  const Vector6d xi = RandomTangent(&rng, 0.1);
  const Rigid3d a_from_world = measured * Rigid3d::Exp(xi) * b_from_world;
  const auto cost = MakeRelativePoseCost(measured, Matrix6d::Identity());
  const Vector6d r = Evaluate(*cost, Block(a_from_world), Block(b_from_world));
  EXPECT_LT((r - xi).norm(), 1e-9);
  // Blocks swapped: the cost compares b_from_a with the measurement, far from xi.
  EXPECT_GT((Evaluate(*cost, Block(b_from_world), Block(a_from_world)) - xi).norm(), 0.1);
}

// Central differences along the pose manifold's tangent (the update BA makes, R <- Exp(d) R,
// t <- t + d_t) against the automatic Jacobians chained with the manifold's PlusJacobian.
TEST(RelativePoseCost, TangentJacobiansMatchCentralDifferences) {
  std::mt19937 rng(13);
  const ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>> manifold;
  for (int trial = 0; trial < 100; ++trial) {
    const Rigid3d b_from_world = RandomPose(&rng, 3.0, 20.0);
    const Rigid3d measured = RandomPose(&rng, 0.5, 1.0);
    // Small and large discrepancies (near identity the Taylor branch of J_l^-1 is used).
    const double scale = trial % 2 == 0 ? 1e-5 : 0.5;
    const Rigid3d a_from_world = measured * Rigid3d::Exp(RandomTangent(&rng, scale)) * b_from_world;
    const auto cost = MakeRelativePoseCost(measured, RandomSqrtInformation(&rng));
    const Eigen::Matrix<double, 7, 1> blocks[2] = {Block(a_from_world), Block(b_from_world)};
    Eigen::Matrix<double, 6, 7, Eigen::RowMajor> j[2];
    double* jacobians[2] = {j[0].data(), j[1].data()};
    Evaluate(*cost, blocks[0], blocks[1], jacobians);
    for (int block = 0; block < 2; ++block) {
      Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus_jacobian;
      ASSERT_TRUE(manifold.PlusJacobian(blocks[block].data(), plus_jacobian.data()));
      const Matrix6d analytic = j[block] * plus_jacobian;
      Matrix6d numeric;
      const double h = 1e-6;
      for (int k = 0; k < 6; ++k) {
        Vector6d r_side[2];
        for (int side = 0; side < 2; ++side) {
          Vector6d delta = Vector6d::Zero();
          delta(k) = side == 0 ? h : -h;
          Eigen::Matrix<double, 7, 1> moved[2] = {blocks[0], blocks[1]};
          ASSERT_TRUE(manifold.Plus(blocks[block].data(), delta.data(), moved[block].data()));
          r_side[side] = Evaluate(*cost, moved[0], moved[1]);
        }
        numeric.col(k) = (r_side[0] - r_side[1]) / (2.0 * h);
      }
      // Entries are O(1-50) (translations of 20 m enter the rotation columns); truncation
      // h^2 |r'''| and rounding eps |r| / h leave ~1e-8; a wrong term is O(1).
      const double relative = (analytic - numeric).cwiseAbs().maxCoeff() / analytic.cwiseAbs().maxCoeff();
      EXPECT_LT(relative, 1e-6) << trial << " block " << block << "\n" << analytic << "\n" << numeric;
    }
  }
}

TEST(RelativePoseCost, SqrtInformationFromSigmasWeighsEachAxis) {
  const Matrix6d s = SqrtInformationFromSigmas(0.02, 0.01);
  EXPECT_DOUBLE_EQ(s(0, 0), 50.0);
  EXPECT_DOUBLE_EQ(s(5, 5), 100.0);
  EXPECT_DOUBLE_EQ(s(0, 5), 0.0);
}

}  // namespace
}  // namespace vismap::frontend
