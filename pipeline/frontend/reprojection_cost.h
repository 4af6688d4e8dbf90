// The reprojection residual of one stereo-keyframe observation (one term of the bundle
// adjustment cost, thesis Eq. 3.9, in the left or the right camera, the right one through the
// fixed stereo extrinsic of Eq. 3.4) with hand-written Jacobians (the blocks A and B of
// Eq. 3.19), for the local BA (local_ba.h).
//
// Parameters: the keyframe's left_from_world as one 7-vector, a unit quaternion q = (x, y, z, w)
// in Eigen's storage order followed by the translation t (the BA puts the product of
// ceres::EigenQuaternionManifold and R^3 on it); the point v in world coordinates.
//   p_left = R(q) v + t;   p = p_left (left camera) or p = R_rl p_left + t_rl (right camera)
//   r      = (fx X/Z + cx - u,  fy Y/Z + cy - v_px),   (X, Y, Z) = p, (u, v_px) ideal pixels
// Jacobians, with P = dr/dp = [fx/Z 0 -fx X/Z^2; 0 fy/Z -fy Y/Z^2] and C = I (left) or R_rl
// (right):
//   dr/dv = P C R(q),   dr/dt = P C,   dr/dq = P C df/dq,
// where f(q) = v + 2w (u x v) + 2 u x (u x v), u = (x, y, z), is the rotation formula Eigen
// (and the former automatic-differentiation cost) evaluates: with s = 2 u x v,
//   df/dw = s,   df/du = -2w [v]x - [s]x - 2 [u]x [v]x   ([a]x: the cross-product matrix).
// This is the ambient 2x4 Jacobian; Ceres chains it with the manifold's PlusJacobian, which
// gives the tangent Jacobian P C (-2 [R v]x) (Ceres's quaternion update Exp(delta) rotates by
// 2 |delta|), exactly as it did for the automatic derivatives.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "pipeline/core/camera.h"
#include "pipeline/core/geometry.h"

namespace vismap::frontend {

class StereoReprojectionCost final : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  // `right_from_left` is used when `right` is true (the observation is in the right image).
  StereoReprojectionCost(const Eigen::Vector2d& observed_ideal, const PinholeCamera& camera, bool right,
                         const Rigid3d& right_from_left);

  // parameters = {(q, t) (7), point_in_world (3)}; either of jacobians[i] may be null (fixed
  // blocks). Always returns true, as the automatic cost did: points behind a camera are kept
  // out of the problem by the caller.
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  // The same residual with the Jacobians in the pose manifold's tangent space, which Ceres
  // obtains as the ambient 2x7 times the PlusJacobian: d/d(delta_rotation) = P C (-2 [R v]x),
  // d/d(delta_t) = P C (2x6, row-major), d/dv = P C R (2x3); either may be null.
  void EvaluateTangent(const double* pose, const double* point_in_world, double* residual,
                       double* pose_jacobian, double* point_jacobian) const;
  // The same, given the pose quaternion's toRotationMatrix() (a solver computes it once per pose
  // and pass, not once per term): the same bits.
  void EvaluateTangent(const Eigen::Matrix3d& rotation, const double* pose, const double* point_in_world,
                       double* residual, double* pose_jacobian, double* point_jacobian) const;

 private:
  Eigen::Vector2d observed_ideal_;
  double fx_, fy_, cx_, cy_;
  bool right_;
  Eigen::Matrix3d rotation_rl_;
  Eigen::Vector3d translation_rl_;
};

}  // namespace vismap::frontend
