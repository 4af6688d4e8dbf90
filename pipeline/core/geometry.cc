#include "pipeline/core/geometry.h"

#include <cmath>

#include <Eigen/LU>

namespace vismap {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Matrix3d So3Exp(const Eigen::Vector3d& omega) {
  const double theta = omega.norm();
  if (theta < 1e-12) return Eigen::Matrix3d::Identity() + Skew(omega);
  return Eigen::AngleAxisd(theta, omega / theta).toRotationMatrix();
}

Eigen::Vector3d So3Log(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.angle() * aa.axis();
}

Rigid3d Rigid3d::FromMatrix(const Eigen::Matrix4d& m) {
  return Rigid3d(Eigen::Matrix3d(m.topLeftCorner<3, 3>()), Eigen::Vector3d(m.topRightCorner<3, 1>()));
}

Eigen::Matrix4d Rigid3d::ToMatrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation.toRotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Matrix<double, 3, 4> Rigid3d::ToMatrix3x4() const { return ToMatrix().topRows<3>(); }

Rigid3d Rigid3d::Inverse() const {
  const Eigen::Quaterniond inv = rotation.conjugate();
  return Rigid3d(inv, -(inv * translation));
}

// Left Jacobian of SO(3); used by the SE(3) exponential (Barfoot, "State Estimation for
// Robotics", Eq. 7.77).
static Eigen::Matrix3d So3LeftJacobian(const Eigen::Vector3d& omega) {
  const double theta = omega.norm();
  const Eigen::Matrix3d w = Skew(omega);
  if (theta < 1e-8) return Eigen::Matrix3d::Identity() + 0.5 * w;
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(theta)) / t2 * w +
         (theta - std::sin(theta)) / (t2 * theta) * w * w;
}

Rigid3d Rigid3d::Exp(const Eigen::Matrix<double, 6, 1>& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d omega = xi.tail<3>();
  return Rigid3d(So3Exp(omega), So3LeftJacobian(omega) * rho);
}

Eigen::Matrix<double, 6, 1> Rigid3d::Log() const {
  const Eigen::Vector3d omega = So3Log(rotation.toRotationMatrix());
  Eigen::Matrix<double, 6, 1> xi;
  xi.head<3>() = So3LeftJacobian(omega).inverse() * translation;
  xi.tail<3>() = omega;
  return xi;
}

Eigen::Matrix4d Sim3d::ToMatrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation.toRotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Sim3d Sim3d::Inverse() const {
  const Eigen::Quaterniond inv = rotation.conjugate();
  return Sim3d(1.0 / scale, inv, -(inv * translation) / scale);
}

double WrapAngle(double radians) {
  double a = std::fmod(radians + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

double RotationAngle(const Eigen::Matrix3d& rotation) {
  const double c = std::max(-1.0, std::min(1.0, 0.5 * (rotation.trace() - 1.0)));
  return std::acos(c);
}

}  // namespace vismap
