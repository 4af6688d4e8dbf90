// Rigid and similarity transforms on Eigen.
//
// Convention, used everywhere: a transform named `b_from_a` maps coordinates in frame a to
// frame b: point_in_b = b_from_a * point_in_a. Composition reads right to left:
// c_from_a = c_from_b * b_from_a. Camera frames are optical (x right, y down, z forward).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vismap {

// SO(3) exponential map (Rodrigues' formula): axis-angle vector -> rotation.
Eigen::Matrix3d So3Exp(const Eigen::Vector3d& omega);
// SO(3) logarithm: rotation -> axis-angle vector with angle in [0, pi].
Eigen::Vector3d So3Log(const Eigen::Matrix3d& rotation);
// The skew-symmetric matrix [v]x with [v]x w = v x w.
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);

struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  Rigid3d(const Eigen::Quaterniond& r, const Eigen::Vector3d& t) : rotation(r.normalized()), translation(t) {}
  Rigid3d(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : rotation(Eigen::Quaterniond(r).normalized()), translation(t) {}

  static Rigid3d FromMatrix(const Eigen::Matrix4d& m);
  Eigen::Matrix4d ToMatrix() const;
  Eigen::Matrix<double, 3, 4> ToMatrix3x4() const;
  Rigid3d Inverse() const;

  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
    return rotation * point + translation;
  }
  Rigid3d operator*(const Rigid3d& other) const {
    return Rigid3d(rotation * other.rotation, rotation * other.translation + translation);
  }

  // SE(3) exponential / logarithm with the tangent ordered (rho, omega): 6-vector.
  static Rigid3d Exp(const Eigen::Matrix<double, 6, 1>& xi);
  Eigen::Matrix<double, 6, 1> Log() const;
};

// Similarity transform: x -> scale * R x + t.
struct Sim3d {
  double scale = 1.0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Sim3d() = default;
  Sim3d(double s, const Eigen::Quaterniond& r, const Eigen::Vector3d& t)
      : scale(s), rotation(r.normalized()), translation(t) {}
  Sim3d(double s, const Eigen::Matrix3d& r, const Eigen::Vector3d& t)
      : scale(s), rotation(Eigen::Quaterniond(r).normalized()), translation(t) {}

  Eigen::Matrix4d ToMatrix() const;
  Sim3d Inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
    return scale * (rotation * point) + translation;
  }
  Sim3d operator*(const Sim3d& other) const {
    return Sim3d(scale * other.scale, rotation * other.rotation,
                 scale * (rotation * other.translation) + translation);
  }
  // Applies to a pose world_from_cam: rotation composes, the centre is transformed.
  Rigid3d TransformPose(const Rigid3d& world_from_cam) const {
    return Rigid3d(rotation * world_from_cam.rotation, (*this) * world_from_cam.translation);
  }
};

// Wraps an angle to (-pi, pi].
double WrapAngle(double radians);
// The rotation angle (radians, in [0, pi]) of a rotation matrix.
double RotationAngle(const Eigen::Matrix3d& rotation);

}  // namespace vismap
