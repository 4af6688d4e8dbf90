// Robust pose refinement of one camera against known map points (thesis §4.2.2.2):
// minimize sum_j rho(d(x_j, K C_t X_j)) (Eq. 4.10) with Tukey's rho, k = 4.6851 sigma and
// sigma from the residual norms by Eq. 3.27, by at most `max_iterations` reweighted
// Levenberg-Marquardt steps (Fig. 3.8: sigma -> weights -> shift vector -> update).
//
// Pose update: cam_from_world <- Exp(xi) * cam_from_world with xi = (rho, omega) in se(3),
// a minimal, singularity-free 6-parameter step around the current estimate.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pipeline/core/camera.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/robust.h"

namespace vismap::frontend {

struct Correspondence2d3d {
  Eigen::Vector3d point_in_world;
  Eigen::Vector2d pixel;  // measured (distorted) pixel
};

struct PoseRefinementOptions {
  int max_iterations = 10;   // reweighted iterations (thesis: at most ten)
  double tukey_c = kTukeyC;  // k = tukey_c * sigma
  // Floor on sigma [px]: with near-perfect correspondences Eq. 3.27 tends to 0 and Tukey
  // would reject everything; 0.5 px is below any real keypoint localization noise.
  double min_sigma_px = 0.5;
  int min_correspondences = 6;
  // A final sigma above this means the matches do not agree on any pose (Eq. 3.27 adapts to
  // garbage as readily as to noise): the refinement reports failure instead of a pose.
  double max_final_sigma_px = 3.0;
  double step_tolerance = 1e-9;  // stop when |xi| falls below this
  bool Check(std::string* error) const;
};

struct PoseRefinementSummary {
  bool success = false;  // enough correspondences and a finite pose
  int iterations = 0;
  double sigma_px = 0.0;    // robust sigma of the last iteration
  double tukey_k_px = 0.0;  // its cut-off
  int num_inliers = 0;      // residual <= k at the final pose
  double inlier_rms_px = 0.0;
  std::vector<bool> inlier;  // per correspondence
};

// The 2x6 Jacobian of the ideal pinhole projection of point_in_cam with respect to the
// left-multiplied twist xi = (rho, omega): d/dxi pi(Exp(xi) * p) at xi = 0.
Eigen::Matrix<double, 2, 6> ProjectionJacobian(double fx, double fy, const Eigen::Vector3d& point_in_cam);

// Refines *cam_from_world in place. Fails (leaving the input unchanged) with fewer than
// min_correspondences inliers, a final sigma above max_final_sigma_px, or a non-finite pose.
PoseRefinementSummary RefinePose(const PinholeCamera& camera, const std::vector<Correspondence2d3d>& matches,
                                 const PoseRefinementOptions& options, Rigid3d* cam_from_world);

}  // namespace vismap::frontend
