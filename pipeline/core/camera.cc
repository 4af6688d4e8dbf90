#include "pipeline/core/camera.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include <Eigen/LU>

namespace vismap {

bool PinholeCamera::HasDistortion() const {
  for (double k : kc)
    if (k != 0.0) return true;
  return false;
}

bool PinholeCamera::Check(std::string* error) const {
  std::ostringstream out;
  if (width <= 0 || height <= 0) out << "image size must be positive, got " << width << "x" << height;
  else if (!(fx > 0.0) || !(fy > 0.0)) out << "focal lengths must be positive, got fx=" << fx << " fy=" << fy;
  else if (!std::isfinite(cx) || !std::isfinite(cy)) out << "principal point is not finite";
  else {
    for (double k : kc)
      if (!std::isfinite(k)) out << "distortion coefficient is not finite";
  }
  if (out.str().empty()) return true;
  if (error) *error = out.str();
  return false;
}

Eigen::Vector2d PinholeCamera::Distort(const Eigen::Vector2d& n) const {
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (kc[0] + r2 * (kc[1] + r2 * kc[4]));
  return {x * radial + 2.0 * kc[2] * x * y + kc[3] * (r2 + 2.0 * x * x),
          y * radial + kc[2] * (r2 + 2.0 * y * y) + 2.0 * kc[3] * x * y};
}

Eigen::Vector2d PinholeCamera::Undistort(const Eigen::Vector2d& d) const {
  if (!HasDistortion()) return d;
  // Fixed-point iteration as Bouguet's comp_distortion_oulu, then Newton polish steps.
  Eigen::Vector2d n = d;
  for (int i = 0; i < 20; ++i) {
    const double x = n.x(), y = n.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (kc[0] + r2 * (kc[1] + r2 * kc[4]));
    const Eigen::Vector2d tangential(2.0 * kc[2] * x * y + kc[3] * (r2 + 2.0 * x * x),
                                     kc[2] * (r2 + 2.0 * y * y) + 2.0 * kc[3] * x * y);
    const Eigen::Vector2d next = (d - tangential) / radial;
    // At a fixed point to the last bit every further iteration gives the same bits: stop.
    if (std::memcmp(next.data(), n.data(), sizeof(double) * 2) == 0) break;
    n = next;
  }
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector2d residual = Distort(n) - d;
    if (residual.norm() < 1e-15) break;
    const double h = 1e-7;
    Eigen::Matrix2d jac;
    jac.col(0) = (Distort(n + Eigen::Vector2d(h, 0)) - Distort(n - Eigen::Vector2d(h, 0))) / (2 * h);
    jac.col(1) = (Distort(n + Eigen::Vector2d(0, h)) - Distort(n - Eigen::Vector2d(0, h))) / (2 * h);
    n -= jac.inverse() * residual;
  }
  return n;
}

Eigen::Vector2d PinholeCamera::Project(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d d = Distort(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector2d PinholeCamera::ProjectIdeal(const Eigen::Vector3d& p) const {
  return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
}

Eigen::Vector2d PinholeCamera::PixelToNormalized(const Eigen::Vector2d& pixel) const {
  return Undistort(Eigen::Vector2d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy));
}

Eigen::Vector2d PinholeCamera::NormalizedToPixelIdeal(const Eigen::Vector2d& n) const {
  return {fx * n.x() + cx, fy * n.y() + cy};
}

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return k;
}

PinholeCamera PinholeCamera::Ideal() const {
  PinholeCamera ideal = *this;
  ideal.kc = {0.0, 0.0, 0.0, 0.0, 0.0};
  return ideal;
}

bool PinholeCamera::InImage(const Eigen::Vector2d& pixel, double border) const {
  return pixel.x() >= -0.5 + border && pixel.y() >= -0.5 + border &&
         pixel.x() < width - 0.5 - border && pixel.y() < height - 0.5 - border;
}

}  // namespace vismap
