#include "pipeline/frontend/relative_pose_cost.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>

#include "pipeline/core/errors.h"

namespace vismap::frontend {

namespace {

// The SE(3) logarithm of (q, t) with Rigid3d::Log's ordering (rho, omega).
template <typename T>
Eigen::Matrix<T, 6, 1> Se3Log(const Eigen::Quaternion<T>& q, const Eigen::Matrix<T, 3, 1>& t) {
  // Ceres's conversion is Jet-safe near the identity and returns the angle in [-pi, pi].
  const T wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  Eigen::Matrix<T, 3, 1> omega;
  ceres::QuaternionToAngleAxis(wxyz, omega.data());
  const T theta_sq = omega.squaredNorm();
  // J_l^-1 = I - 1/2 [w]x + c [w]x^2,  c = 1/theta^2 - (1 + cos theta) / (2 theta sin theta),
  // with the Taylor series c = 1/12 + theta^2/720 near 0 (Barfoot Eq. 7.78).
  T c;
  if (theta_sq < T(1e-8)) {
    c = T(1.0 / 12.0) + theta_sq / T(720.0);
  } else {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T theta = sqrt(theta_sq);
    c = T(1.0) / theta_sq - (T(1.0) + cos(theta)) / (T(2.0) * theta * sin(theta));
  }
  const Eigen::Matrix<T, 3, 1> wt = omega.cross(t);
  Eigen::Matrix<T, 6, 1> xi;
  xi.template head<3>() = t - T(0.5) * wt + c * omega.cross(wt);
  xi.template tail<3>() = omega;
  return xi;
}

struct RelativePoseFunctor {
  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_a(pose_a);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_a(pose_a + 4);
    const Eigen::Map<const Eigen::Quaternion<T>> q_b(pose_b);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_b(pose_b + 4);
    // a_from_b = a_from_world * world_from_b.
    const Eigen::Quaternion<T> q_ab = q_a * q_b.conjugate();
    const Eigen::Matrix<T, 3, 1> t_ab = t_a - q_ab * t_b;
    // error = measured^-1 * a_from_b.
    const Eigen::Quaternion<T> q_m_inv = measured_inverse.rotation.cast<T>();
    const Eigen::Quaternion<T> q_e = q_m_inv * q_ab;
    const Eigen::Matrix<T, 3, 1> t_e = q_m_inv * t_ab + measured_inverse.translation.cast<T>();
    const Eigen::Matrix<T, 6, 1> xi = Se3Log(q_e, t_e);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = sqrt_information.cast<T>() * xi;
    return true;
  }
  Rigid3d measured_inverse;
  Matrix6d sqrt_information;
};

}  // namespace

std::unique_ptr<ceres::CostFunction> MakeRelativePoseCost(const Rigid3d& measured_a_from_b,
                                                          const Matrix6d& sqrt_information) {
  VISMAP_CHECK(sqrt_information.allFinite(), "relative pose factor: non-finite sqrt information");
  return std::make_unique<ceres::AutoDiffCostFunction<RelativePoseFunctor, 6, 7, 7>>(
      new RelativePoseFunctor{measured_a_from_b.Inverse(), sqrt_information});
}

Vector6d RelativePoseResidual(const Rigid3d& a_from_world, const Rigid3d& b_from_world,
                              const Rigid3d& measured_a_from_b, const Matrix6d& sqrt_information) {
  return sqrt_information * (measured_a_from_b.Inverse() * a_from_world * b_from_world.Inverse()).Log();
}

Matrix6d SqrtInformationFromSigmas(double sigma_t_m, double sigma_r_rad) {
  VISMAP_CHECK(sigma_t_m > 0.0 && sigma_r_rad > 0.0, "relative pose factor: sigmas must be > 0");
  Vector6d d;
  d << Eigen::Vector3d::Constant(1.0 / sigma_t_m), Eigen::Vector3d::Constant(1.0 / sigma_r_rad);
  return d.asDiagonal();
}

}  // namespace vismap::frontend
