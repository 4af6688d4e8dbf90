// The reprojection residual of one stereo-keyframe observation (thesis Eq. 3.16 on the left
// or the right camera) with hand-written Jacobians, for the local BA (local_ba.h).
//
// Parameters: the keyframe's left_from_world as one 7-vector, a unit quaternion q = (x, y, z, w)
// in Eigen's storage order followed by the translation t (the BA puts the product of
// ceres::EigenQuaternionManifold and the Euclidean 3-space on it); the point in world
// coordinates. Residual in ideal (undistorted) pixels:
//   p_left  = R(q) p_world + t,              p = p_left  (left camera)
//                                             p = R_rl p_left + t_rl  (right camera, fixed extrinsic)
//   r       = (fx X/Z + cx - u, fy Y/Z + cy - v),  (X, Y, Z) = p.
// The Jacobian with respect to q is the ambient 2x4 one of the rotation formula Eigen (and
// the former automatic-differentiation cost) evaluates, R(q) v = v + 2w (u x v) + 2 u x (u x v)
// with u = (x, y, z); Ceres chains it with the manifold's 4x3 PlusJacobian, exactly as it did
// for the automatic derivatives.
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

 private:
  Eigen::Vector2d observed_ideal_;
  double fx_, fy_, cx_, cy_;
  bool right_;
  Eigen::Matrix3d rotation_rl_;
  Eigen::Vector3d translation_rl_;
};

}  // namespace vismap::frontend
