#include "pipeline/frontend/reprojection_cost.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <random>

#include "pipeline/frontend/test_scene.h"

namespace vismap::frontend {
namespace {

// The local BA's former cost (automatic derivatives), kept here as the reference: the same
// residual written once with templates, differentiated by Ceres's Jets.
struct AutoDiffReprojection {
  template <typename T>
  bool operator()(const T* q, const T* t, const T* point, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(t);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_world(point);
    Eigen::Matrix<T, 3, 1> p = rotation * p_world + translation;
    if (right) p = r_rl.cast<T>() * p + t_rl.cast<T>();
    residual[0] = T(fx) * p.x() / p.z() + T(cx) - T(observed.x());
    residual[1] = T(fy) * p.y() / p.z() + T(cy) - T(observed.y());
    return true;
  }
  Eigen::Vector2d observed;
  double fx, fy, cx, cy;
  bool right;
  Eigen::Matrix3d r_rl;
  Eigen::Vector3d t_rl;
};

// A random keyframe pose, a point in front of the observing camera (0.5-60 m, the depths of
// the KITTI map, inside a 90 deg cone) and an observation a few pixels off its projection.
struct Probe {
  Eigen::Quaterniond left_from_world;
  Eigen::Vector3d translation, point_in_world;
  Eigen::Vector2d observed;
};

Probe RandomProbe(std::mt19937* rng, const StereoRig& rig, bool right) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(0.5, 60.0);
  Probe p;
  p.left_from_world = Eigen::Quaterniond(So3Exp(Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * 3.0));
  p.translation = Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * 20.0;
  const double z = depth(*rng);
  const Eigen::Vector3d in_cam(u(*rng) * z, u(*rng) * z, z);
  const Rigid3d cam_from_left = right ? rig.right_from_left : Rigid3d();
  const Rigid3d left_from_world(p.left_from_world, p.translation);
  p.point_in_world = (cam_from_left * left_from_world).Inverse() * in_cam;
  p.observed = rig.camera(right ? CameraSide::kRight : CameraSide::kLeft).ProjectIdeal(in_cam) +
               Eigen::Vector2d(u(*rng), u(*rng)) * 5.0;
  return p;
}

StereoRig KittiLikeRig() {
  StereoRig rig = testing::MakeRig();
  for (PinholeCamera* c : {&rig.left, &rig.right}) {
    c->fx = 718.856;
    c->fy = 720.5;
    c->cx = 607.19;
    c->cy = 185.2;
  }
  // A slightly rotated extrinsic so that R_rl's part of the chain rule is exercised.
  rig.right_from_left =
      Rigid3d(So3Exp(Eigen::Vector3d(0.01, -0.02, 0.005)), Eigen::Vector3d(-0.537, 0.003, -0.01));
  return rig;
}

TEST(ReprojectionCost, JacobiansMatchAutomaticDifferentiation) {
  const StereoRig rig = KittiLikeRig();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const bool right = trial % 2 == 1;
    const Probe p = RandomProbe(&rng, rig, right);
    const PinholeCamera& cam = rig.camera(right ? CameraSide::kRight : CameraSide::kLeft);
    const StereoReprojectionCost analytic(p.observed, cam, right, rig.right_from_left);
    const ceres::AutoDiffCostFunction<AutoDiffReprojection, 2, 4, 3, 3> automatic(new AutoDiffReprojection{
        p.observed, cam.fx, cam.fy, cam.cx, cam.cy, right, rig.right_from_left.rotation.toRotationMatrix(),
        rig.right_from_left.translation});
    const double* parameters[3] = {p.left_from_world.coeffs().data(), p.translation.data(),
                                   p.point_in_world.data()};
    Eigen::Vector2d r_analytic, r_automatic;
    Eigen::Matrix<double, 2, 4, Eigen::RowMajor> jq_a, jq_ad;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jt_a, jt_ad, jp_a, jp_ad;
    double* j_analytic[3] = {jq_a.data(), jt_a.data(), jp_a.data()};
    double* j_automatic[3] = {jq_ad.data(), jt_ad.data(), jp_ad.data()};
    ASSERT_TRUE(analytic.Evaluate(parameters, r_analytic.data(), j_analytic));
    ASSERT_TRUE(automatic.Evaluate(parameters, r_automatic.data(), j_automatic));
    // The same formula in the same order of operations: the residuals agree to the last bit
    // or two. The Jacobians are exact derivatives of that formula, computed in a different
    // order: rounding only, relative 1e-16 per operation over ~30 operations, entries up to
    // ~1e5 (fx |p| / Z at 0.5 m). 1e-10 of the largest entry leaves 4 orders of margin.
    EXPECT_NEAR((r_analytic - r_automatic).norm(), 0.0, 1e-9 * (1.0 + r_automatic.norm())) << trial;
    const double scale =
        std::max({jq_ad.cwiseAbs().maxCoeff(), jt_ad.cwiseAbs().maxCoeff(), jp_ad.cwiseAbs().maxCoeff()});
    EXPECT_LT((jq_a - jq_ad).cwiseAbs().maxCoeff(), 1e-10 * scale) << trial << "\n" << jq_a << "\n" << jq_ad;
    EXPECT_LT((jt_a - jt_ad).cwiseAbs().maxCoeff(), 1e-10 * scale) << trial;
    EXPECT_LT((jp_a - jp_ad).cwiseAbs().maxCoeff(), 1e-10 * scale) << trial;
  }
}

// Independent of the formula: central differences along the quaternion manifold's tangent,
// x <- Plus(x, delta) (the update the BA makes), and along t and the point, against the
// analytic Jacobian chained with the manifold's PlusJacobian (what Ceres uses).
TEST(ReprojectionCost, TangentJacobiansMatchCentralDifferences) {
  const StereoRig rig = KittiLikeRig();
  std::mt19937 rng(11);
  const ceres::EigenQuaternionManifold manifold;
  for (int trial = 0; trial < 200; ++trial) {
    const bool right = trial % 2 == 0;
    const Probe p = RandomProbe(&rng, rig, right);
    const StereoReprojectionCost cost(p.observed, rig.camera(right ? CameraSide::kRight : CameraSide::kLeft),
                                      right, rig.right_from_left);
    const Eigen::Vector4d q = p.left_from_world.coeffs();
    Eigen::Matrix<double, 2, 4, Eigen::RowMajor> jq;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jt, jp;
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus_jacobian;
    ASSERT_TRUE(manifold.PlusJacobian(q.data(), plus_jacobian.data()));
    {
      const double* parameters[3] = {q.data(), p.translation.data(), p.point_in_world.data()};
      double* jacobians[3] = {jq.data(), jt.data(), jp.data()};
      Eigen::Vector2d r;
      ASSERT_TRUE(cost.Evaluate(parameters, r.data(), jacobians));
    }
    Eigen::Matrix<double, 2, 9> analytic;
    analytic << jq * plus_jacobian, jt, jp;
    // Column k of the numeric Jacobian: (r(x + h e_k) - r(x - h e_k)) / 2h, on the manifold
    // for the rotation (h in the tangent's units), plainly for t and the point (metres).
    Eigen::Matrix<double, 2, 9> numeric;
    const double h = 1e-6;
    for (int k = 0; k < 9; ++k) {
      Eigen::Vector2d r_side[2];
      for (int side = 0; side < 2; ++side) {
        const double step = side == 0 ? h : -h;
        Eigen::Vector4d q_moved = q;
        Eigen::Vector3d t_moved = p.translation, point_moved = p.point_in_world;
        if (k < 3) {
          Eigen::Vector3d delta = Eigen::Vector3d::Zero();
          delta(k) = step;
          ASSERT_TRUE(manifold.Plus(q.data(), delta.data(), q_moved.data()));
        } else if (k < 6) {
          t_moved(k - 3) += step;
        } else {
          point_moved(k - 6) += step;
        }
        const double* parameters[3] = {q_moved.data(), t_moved.data(), point_moved.data()};
        ASSERT_TRUE(cost.Evaluate(parameters, r_side[side].data(), nullptr));
      }
      numeric.col(k) = (r_side[0] - r_side[1]) / (2.0 * h);
    }
    // Truncation h^2 |r'''| / 6 and rounding eps |r| / h: residuals reach ~1e3 px and
    // derivatives ~1e4 px per unit here, so the numeric columns carry ~1e-6 absolute error,
    // ~1e-9 of the largest entry (measured worst 3e-10); 1e-6 relative leaves a wide margin while a wrong
    // sign, a missing factor 2 (the manifold's angle convention) or a transposed block is of order 1.
    const double relative_error = (analytic - numeric).cwiseAbs().maxCoeff() / analytic.cwiseAbs().maxCoeff();
    EXPECT_LT(relative_error, 1e-6) << trial << "\n" << analytic << "\n" << numeric;
  }
}

TEST(ReprojectionCost, FixedBlocksGetNoJacobianAndTheSameResidual) {
  const StereoRig rig = KittiLikeRig();
  std::mt19937 rng(3);
  const Probe p = RandomProbe(&rng, rig, true);
  const StereoReprojectionCost cost(p.observed, rig.right, true, rig.right_from_left);
  const double* parameters[3] = {p.left_from_world.coeffs().data(), p.translation.data(),
                                 p.point_in_world.data()};
  Eigen::Vector2d r_plain, r_point_only;
  Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jp_only, jp_all;
  Eigen::Matrix<double, 2, 4, Eigen::RowMajor> jq;
  Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jt;
  double* point_only[3] = {nullptr, nullptr, jp_only.data()};
  double* all[3] = {jq.data(), jt.data(), jp_all.data()};
  ASSERT_TRUE(cost.Evaluate(parameters, r_plain.data(), nullptr));
  ASSERT_TRUE(cost.Evaluate(parameters, r_point_only.data(), point_only));
  Eigen::Vector2d r_all;
  ASSERT_TRUE(cost.Evaluate(parameters, r_all.data(), all));
  EXPECT_EQ(r_plain, r_point_only);
  EXPECT_EQ(r_plain, r_all);
  EXPECT_EQ(jp_only, jp_all);
  EXPECT_GT(r_plain.norm(), 0.0);  // the probe's observation is a few pixels off

  // The residual is the projection minus the observation: zero when observed exactly there,
  // through the right camera's extrinsic.
  const Eigen::Vector3d in_right =
      rig.right_from_left * (Rigid3d(p.left_from_world, p.translation) * p.point_in_world);
  const StereoReprojectionCost exact(rig.right.ProjectIdeal(in_right), rig.right, true, rig.right_from_left);
  Eigen::Vector2d r_exact;
  ASSERT_TRUE(exact.Evaluate(parameters, r_exact.data(), nullptr));
  EXPECT_LT(r_exact.norm(), 1e-9);
}

}  // namespace
}  // namespace vismap::frontend
