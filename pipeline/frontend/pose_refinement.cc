#include "pipeline/frontend/pose_refinement.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace vismap::frontend {

bool PoseRefinementOptions::Check(std::string* error) const {
  if (max_iterations < 1) {
    *error = "pose refinement: max_iterations must be >= 1";
    return false;
  }
  if (!(tukey_c > 0.0) || !(min_sigma_px > 0.0) || !(max_final_sigma_px >= min_sigma_px)) {
    *error = "pose refinement: need tukey_c > 0 and 0 < min_sigma_px <= max_final_sigma_px";
    return false;
  }
  if (min_correspondences < 3) {
    *error = "pose refinement: min_correspondences must be >= 3";
    return false;
  }
  return true;
}

Eigen::Matrix<double, 2, 6> ProjectionJacobian(double fx, double fy, const Eigen::Vector3d& p) {
  const double iz = 1.0 / p.z();
  Eigen::Matrix<double, 2, 3> d_proj;
  d_proj << fx * iz, 0.0, -fx * p.x() * iz * iz, 0.0, fy * iz, -fy * p.y() * iz * iz;
  // d(Exp(xi) p)/dxi at 0 = [I | -[p]x] for xi = (rho, omega).
  Eigen::Matrix<double, 3, 6> d_point;
  d_point.leftCols<3>().setIdentity();
  d_point.rightCols<3>() = -Skew(p);
  return d_proj * d_point;
}

namespace {

// At one pose: each correspondence's point in the camera, its residual and the residual's norm
// (kept for the Jacobians, weights and costs at that pose, so that none is computed twice).
struct Residuals {
  std::vector<Eigen::Vector3d> point_in_cam;
  std::vector<Eigen::Vector2d> r;  // ideal-pixel residuals (projection - observation)
  std::vector<double> r_norm;      // |r|
  std::vector<bool> valid;         // in front of the camera
  int num_valid = 0;
};

// The valid residuals' norms in correspondence order, for the robust sigma.
std::vector<double> ValidNorms(const Residuals& res) {
  std::vector<double> norms;
  norms.reserve(res.num_valid);
  for (size_t i = 0; i < res.r_norm.size(); ++i)
    if (res.valid[i]) norms.push_back(res.r_norm[i]);
  return norms;
}

Residuals Evaluate(const PinholeCamera& cam, const std::vector<Eigen::Vector2d>& observed,
                   const std::vector<Correspondence2d3d>& matches, const Rigid3d& cam_from_world) {
  Residuals out;
  out.point_in_cam.resize(matches.size());
  out.r.resize(matches.size());
  out.r_norm.resize(matches.size());
  out.valid.resize(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    const Eigen::Vector3d p = cam_from_world * matches[i].point_in_world;
    out.point_in_cam[i] = p;
    out.valid[i] = p.z() > 1e-6;
    if (!out.valid[i]) continue;
    out.r[i] = cam.ProjectIdeal(p) - observed[i];
    out.r_norm[i] = out.r[i].norm();
    ++out.num_valid;
  }
  return out;
}

double RobustCost(const Residuals& res, double k) {
  double cost = 0.0;
  for (size_t i = 0; i < res.r.size(); ++i) cost += res.valid[i] ? TukeyCost(res.r_norm[i], k) : k * k / 6.0;
  return cost;
}

}  // namespace

PoseRefinementSummary RefinePose(const PinholeCamera& camera, const std::vector<Correspondence2d3d>& matches,
                                 const PoseRefinementOptions& options, Rigid3d* cam_from_world) {
  PoseRefinementSummary summary;
  summary.inlier.assign(matches.size(), false);
  // Observations in the ideal (undistorted) pixel frame, once.
  std::vector<Eigen::Vector2d> observed(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    observed[i] = camera.NormalizedToPixelIdeal(camera.PixelToNormalized(matches[i].pixel));
  }
  Rigid3d pose = *cam_from_world;
  Residuals res = Evaluate(camera, observed, matches, pose);
  if (res.num_valid < options.min_correspondences) return summary;

  double lambda = 1e-4;
  double k = options.tukey_c * options.min_sigma_px;
  for (int it = 0; it < options.max_iterations; ++it) {
    // Fig. 3.8: robust scale from the current residuals, then weights, then the step.
    summary.sigma_px = std::max(RobustSigma(ValidNorms(res), 2), options.min_sigma_px);
    k = options.tukey_c * summary.sigma_px;
    Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (size_t i = 0; i < matches.size(); ++i) {
      if (!res.valid[i]) continue;
      const double w = TukeyWeight(res.r_norm[i], k);
      if (w <= 0.0) continue;
      const Eigen::Matrix<double, 2, 6> j = ProjectionJacobian(camera.fx, camera.fy, res.point_in_cam[i]);
      h += w * j.transpose() * j;
      g += w * j.transpose() * res.r[i];
    }
    const double cost = RobustCost(res, k);
    summary.iterations = it + 1;
    // Levenberg-Marquardt damping (Eq. 3.24): retry with more damping until the cost drops.
    bool improved = false;
    Eigen::Matrix<double, 6, 1> xi = Eigen::Matrix<double, 6, 1>::Zero();
    for (int attempt = 0; attempt < 6 && !improved; ++attempt) {
      Eigen::Matrix<double, 6, 6> damped = h;
      damped.diagonal() += lambda * (h.diagonal().array() + 1e-9).matrix();
      xi = damped.ldlt().solve(-g);
      if (!xi.allFinite()) break;
      const Rigid3d candidate = Rigid3d::Exp(xi) * pose;
      Residuals cand = Evaluate(camera, observed, matches, candidate);
      if (cand.num_valid >= options.min_correspondences && RobustCost(cand, k) <= cost) {
        pose = candidate;
        res = std::move(cand);
        lambda = std::max(lambda * 0.1, 1e-7);
        improved = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved || xi.norm() < options.step_tolerance) break;
  }
  if (!pose.translation.allFinite() || !pose.rotation.coeffs().allFinite()) return summary;

  summary.sigma_px = std::max(RobustSigma(ValidNorms(res), 2), options.min_sigma_px);
  summary.tukey_k_px = options.tukey_c * summary.sigma_px;
  double sum_sq = 0.0;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (!res.valid[i] || res.r_norm[i] > summary.tukey_k_px) continue;
    summary.inlier[i] = true;
    ++summary.num_inliers;
    sum_sq += res.r[i].squaredNorm();
  }
  summary.inlier_rms_px = summary.num_inliers > 0 ? std::sqrt(sum_sq / summary.num_inliers) : 0.0;
  summary.success =
      summary.num_inliers >= options.min_correspondences && summary.sigma_px <= options.max_final_sigma_px;
  if (summary.success) *cam_from_world = pose;
  return summary;
}

}  // namespace vismap::frontend
