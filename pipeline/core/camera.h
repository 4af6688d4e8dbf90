// Pinhole camera with Bouguet-style (Caltech toolbox / OpenCV) distortion:
// kc = (k1, k2, p1, p2, k3). For normalized coordinates (x, y), r^2 = x^2 + y^2:
//   x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
//   y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y
//   u = fx x_d + cx,  v = fy y_d + cy        (thesis §3.1.2; Bouguet's toolbox docs)
// Pixel convention: (0, 0) is the centre of the top-left pixel.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

namespace vismap {

struct PinholeCamera {
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  std::array<double, 5> kc = {0.0, 0.0, 0.0, 0.0, 0.0};  // k1, k2, p1, p2, k3

  bool HasDistortion() const;
  // Returns false and fills *error when a field is unusable (non-positive size or focal).
  bool Check(std::string* error) const;

  Eigen::Vector2d Distort(const Eigen::Vector2d& normalized) const;
  // Inverse of Distort by fixed-point iteration (converges for realistic lenses).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted_normalized) const;

  // point_in_cam (z > 0) -> distorted pixel.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_cam) const;
  // Same, without distortion (the ideal pinhole of the undistorted image).
  Eigen::Vector2d ProjectIdeal(const Eigen::Vector3d& point_in_cam) const;
  // Distorted pixel -> normalized, undistorted image coordinates (x, y) with z = 1.
  Eigen::Vector2d PixelToNormalized(const Eigen::Vector2d& pixel) const;
  Eigen::Vector2d NormalizedToPixelIdeal(const Eigen::Vector2d& normalized) const;
  Eigen::Matrix3d K() const;
  // The same intrinsics with distortion removed (the camera of an undistorted image).
  PinholeCamera Ideal() const;
  bool InImage(const Eigen::Vector2d& pixel, double border = 0.0) const;
};

}  // namespace vismap
