#include "pipeline/frontend/reprojection_cost.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <gtest/gtest.h>

#include <random>

#include "pipeline/frontend/test_scene.h"

namespace vismap::frontend {
namespace {

// The local BA's former cost (automatic derivatives), kept here as the reference: the same
// residual written once with templates, differentiated by Ceres's Jets.
struct AutoDiffReprojection {
  template <typename T>
  bool operator()(const T* pose, const T* point, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(pose);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(pose + 4);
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
  Eigen::Matrix<double, 7, 1> pose;  // left_from_world: quaternion x, y, z, w, translation
  Eigen::Vector3d point_in_world;
  Eigen::Vector2d observed;
  Rigid3d LeftFromWorld() const {
    return Rigid3d(Eigen::Quaterniond(pose(3), pose(0), pose(1), pose(2)), pose.tail<3>());
  }
};

Probe RandomProbe(std::mt19937* rng, const StereoRig& rig, bool right) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(0.5, 60.0);
  Probe p;
  p.pose.head<4>() = Eigen::Quaterniond(So3Exp(Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * 3.0)).coeffs();
  p.pose.tail<3>() = Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * 20.0;
  const double z = depth(*rng);
  const Eigen::Vector3d in_cam(u(*rng) * z, u(*rng) * z, z);
  const Rigid3d cam_from_left = right ? rig.right_from_left : Rigid3d();
  p.point_in_world = (cam_from_left * p.LeftFromWorld()).Inverse() * in_cam;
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
    const ceres::AutoDiffCostFunction<AutoDiffReprojection, 2, 7, 3> automatic(new AutoDiffReprojection{
        p.observed, cam.fx, cam.fy, cam.cx, cam.cy, right, rig.right_from_left.rotation.toRotationMatrix(),
        rig.right_from_left.translation});
    const double* parameters[2] = {p.pose.data(), p.point_in_world.data()};
    Eigen::Vector2d r_analytic, r_automatic;
    Eigen::Matrix<double, 2, 7, Eigen::RowMajor> j_pose, j_pose_ad;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> j_point, j_point_ad;
    double* j_analytic[2] = {j_pose.data(), j_point.data()};
    double* j_automatic[2] = {j_pose_ad.data(), j_point_ad.data()};
    ASSERT_TRUE(analytic.Evaluate(parameters, r_analytic.data(), j_analytic));
    ASSERT_TRUE(automatic.Evaluate(parameters, r_automatic.data(), j_automatic));
    // The same formula in the same order of operations: the residuals agree to rounding. The
    // Jacobians are exact derivatives of that formula computed in another order: rounding
    // only, ~1e-16 relative per operation over ~30 operations; 1e-10 of the largest entry
    // leaves a wide margin, while any wrong term is of the order of the entries themselves.
    EXPECT_NEAR((r_analytic - r_automatic).norm(), 0.0, 1e-9 * (1.0 + r_automatic.norm())) << trial;
    const double scale = std::max(j_pose_ad.cwiseAbs().maxCoeff(), j_point_ad.cwiseAbs().maxCoeff());
    EXPECT_LT((j_pose - j_pose_ad).cwiseAbs().maxCoeff(), 1e-10 * scale) << trial << "\n"
                                                                         << j_pose << "\n"
                                                                         << j_pose_ad;
    EXPECT_LT((j_point - j_point_ad).cwiseAbs().maxCoeff(), 1e-10 * scale) << trial;
  }
}

// Independent of the formula: central differences along the pose manifold's tangent,
// x <- Plus(x, delta) (R <- Exp(delta_r) R, t <- t + delta_t: the update the BA makes), and
// along the point, against the analytic Jacobian chained with the manifold's PlusJacobian
// (what Ceres does with it).
TEST(ReprojectionCost, TangentJacobiansMatchCentralDifferences) {
  const StereoRig rig = KittiLikeRig();
  std::mt19937 rng(11);
  const ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>> manifold;
  for (int trial = 0; trial < 200; ++trial) {
    const bool right = trial % 2 == 0;
    const Probe p = RandomProbe(&rng, rig, right);
    const StereoReprojectionCost cost(p.observed, rig.camera(right ? CameraSide::kRight : CameraSide::kLeft),
                                      right, rig.right_from_left);
    Eigen::Matrix<double, 2, 7, Eigen::RowMajor> j_pose;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> j_point;
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus_jacobian;
    ASSERT_TRUE(manifold.PlusJacobian(p.pose.data(), plus_jacobian.data()));
    {
      const double* parameters[2] = {p.pose.data(), p.point_in_world.data()};
      double* jacobians[2] = {j_pose.data(), j_point.data()};
      Eigen::Vector2d r;
      ASSERT_TRUE(cost.Evaluate(parameters, r.data(), jacobians));
    }
    Eigen::Matrix<double, 2, 9> analytic;
    analytic << j_pose * plus_jacobian, j_point;
    // Column k of the numeric Jacobian: (r(x + h e_k) - r(x - h e_k)) / 2h, through the
    // manifold's Plus for the pose (k < 6), plainly for the point (metres).
    Eigen::Matrix<double, 2, 9> numeric;
    const double h = 1e-6;
    for (int k = 0; k < 9; ++k) {
      Eigen::Vector2d r_side[2];
      for (int side = 0; side < 2; ++side) {
        const double step = side == 0 ? h : -h;
        Eigen::Matrix<double, 7, 1> pose_moved = p.pose;
        Eigen::Vector3d point_moved = p.point_in_world;
        if (k < 6) {
          Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
          delta(k) = step;
          ASSERT_TRUE(manifold.Plus(p.pose.data(), delta.data(), pose_moved.data()));
        } else {
          point_moved(k - 6) += step;
        }
        const double* parameters[2] = {pose_moved.data(), point_moved.data()};
        ASSERT_TRUE(cost.Evaluate(parameters, r_side[side].data(), nullptr));
      }
      numeric.col(k) = (r_side[0] - r_side[1]) / (2.0 * h);
    }
    // Truncation h^2 |r'''| / 6 and rounding eps |r| / h: residuals reach ~1e3 px and
    // derivatives ~1e4 px per unit here, so the numeric columns carry ~1e-6 absolute error,
    // ~1e-9 of the largest entry (measured worst 3e-10); 1e-6 relative leaves a wide margin
    // while a wrong sign, a missing factor 2 (the manifold's angle convention) or a
    // transposed block is of order 1.
    const double relative_error = (analytic - numeric).cwiseAbs().maxCoeff() / analytic.cwiseAbs().maxCoeff();
    EXPECT_LT(relative_error, 1e-6) << trial << "\n" << analytic << "\n" << numeric;
    // EvaluateTangent (stereo_ba_solver.h's linearization) gives that chain directly: equal up
    // to rounding (1e-12 of the largest entry; a factor 2 or sign error is of order 1).
    Eigen::Matrix<double, 2, 6, Eigen::RowMajor> t_pose;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> t_point;
    Eigen::Vector2d r_tangent, r_ambient;
    cost.EvaluateTangent(p.pose.data(), p.point_in_world.data(), r_tangent.data(), t_pose.data(), t_point.data());
    const double* parameters[2] = {p.pose.data(), p.point_in_world.data()};
    ASSERT_TRUE(cost.Evaluate(parameters, r_ambient.data(), nullptr));
    Eigen::Matrix<double, 2, 9> tangent;
    tangent << t_pose, t_point;
    EXPECT_LT((tangent - analytic).cwiseAbs().maxCoeff() / analytic.cwiseAbs().maxCoeff(), 1e-12) << trial;
    EXPECT_LT((r_tangent - r_ambient).norm(), 1e-9 * (1.0 + r_ambient.norm())) << trial;
  }
}

TEST(ReprojectionCost, FixedBlocksGetNoJacobianAndTheSameResidual) {
  const StereoRig rig = KittiLikeRig();
  std::mt19937 rng(3);
  const Probe p = RandomProbe(&rng, rig, true);
  const StereoReprojectionCost cost(p.observed, rig.right, true, rig.right_from_left);
  const double* parameters[2] = {p.pose.data(), p.point_in_world.data()};
  Eigen::Vector2d r_plain, r_point_only, r_all;
  Eigen::Matrix<double, 2, 3, Eigen::RowMajor> j_point_only, j_point_all;
  Eigen::Matrix<double, 2, 7, Eigen::RowMajor> j_pose;
  double* point_only[2] = {nullptr, j_point_only.data()};
  double* all[2] = {j_pose.data(), j_point_all.data()};
  ASSERT_TRUE(cost.Evaluate(parameters, r_plain.data(), nullptr));
  ASSERT_TRUE(cost.Evaluate(parameters, r_point_only.data(), point_only));
  ASSERT_TRUE(cost.Evaluate(parameters, r_all.data(), all));
  EXPECT_EQ(r_plain, r_point_only);
  EXPECT_EQ(r_plain, r_all);
  EXPECT_EQ(j_point_only, j_point_all);
  EXPECT_GT(r_plain.norm(), 0.0);  // the probe's observation is a few pixels off

  // The residual is the projection minus the observation: zero when observed exactly there,
  // through the right camera's extrinsic.
  const Eigen::Vector3d in_right = rig.right_from_left * (p.LeftFromWorld() * p.point_in_world);
  const StereoReprojectionCost exact(rig.right.ProjectIdeal(in_right), rig.right, true, rig.right_from_left);
  Eigen::Vector2d r_exact;
  ASSERT_TRUE(exact.Evaluate(parameters, r_exact.data(), nullptr));
  EXPECT_LT(r_exact.norm(), 1e-9);
}

}  // namespace
}  // namespace vismap::frontend
