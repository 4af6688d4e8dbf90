#include "pipeline/core/geometry.h"

#include <random>

#include <gtest/gtest.h>

namespace vismap {
namespace {

Rigid3d RandomRigid(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d omega(n(*rng), n(*rng), n(*rng));
  return Rigid3d(So3Exp(omega), Eigen::Vector3d(n(*rng), n(*rng), n(*rng)) * 5.0);
}

TEST(Geometry, So3ExpLogRoundTrip) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    Eigen::Vector3d omega(n(rng), n(rng), n(rng));
    if (omega.norm() > 3.0) omega *= 3.0 / omega.norm();
    EXPECT_LT((So3Log(So3Exp(omega)) - omega).norm(), 1e-10);
  }
}

TEST(Geometry, RigidInverseAndComposition) {
  std::mt19937 rng(2);
  for (int i = 0; i < 50; ++i) {
    const Rigid3d b_from_a = RandomRigid(&rng);
    const Rigid3d c_from_b = RandomRigid(&rng);
    const Eigen::Vector3d p_in_a(1.0, -2.0, 3.0);
    EXPECT_LT(((c_from_b * b_from_a) * p_in_a - c_from_b * (b_from_a * p_in_a)).norm(), 1e-10);
    EXPECT_LT(((b_from_a.Inverse() * b_from_a) * p_in_a - p_in_a).norm(), 1e-10);
    EXPECT_LT((b_from_a.ToMatrix() * b_from_a.Inverse().ToMatrix() - Eigen::Matrix4d::Identity()).norm(), 1e-10);
  }
}

TEST(Geometry, Se3ExpLogRoundTrip) {
  std::mt19937 rng(3);
  for (int i = 0; i < 50; ++i) {
    const Rigid3d t = RandomRigid(&rng);
    const Rigid3d back = Rigid3d::Exp(t.Log());
    EXPECT_LT((back.ToMatrix() - t.ToMatrix()).norm(), 1e-9);
  }
}

TEST(Geometry, Sim3InverseAndPose) {
  const Sim3d s(2.5, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1, 2, 3));
  const Eigen::Vector3d p(0.5, -1.0, 4.0);
  EXPECT_LT((s.Inverse() * (s * p) - p).norm(), 1e-12);
  EXPECT_NEAR((s * p - s * Eigen::Vector3d::Zero()).norm(), 2.5 * p.norm(), 1e-12);
}

TEST(Geometry, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(0.1 + 4 * M_PI), 0.1, 1e-12);
}

}  // namespace
}  // namespace vismap
