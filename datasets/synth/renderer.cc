#include "datasets/synth/renderer.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace vismap::synth {

Eigen::Vector3d World::MarkerPoint(const MarkerCorner& m) const {
  const WallSegment& w = plan.walls()[m.wall];
  const Eigen::Vector2d a = w.Start(), b = w.End();
  const Eigen::Vector2d p = a + m.u * (b - a).normalized();
  return Eigen::Vector3d(p.x(), p.y(), wall_height - m.v);
}

CameraRays::CameraRays(const PinholeCamera& camera) : camera_(camera) {
  const int w = camera.width, h = camera.height;
  nx_.resize(static_cast<size_t>(w) * h);
  ny_.resize(nx_.size());
  pixel_angle_.resize(nx_.size());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector2d n = camera.PixelToNormalized(Eigen::Vector2d(u, v));
      const size_t i = static_cast<size_t>(v) * w + u;
      nx_[i] = static_cast<float>(n.x());
      ny_[i] = static_cast<float>(n.y());
    }
  }
  // Angular size of a pixel: the geometric mean of its normalized-plane extents.
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      const size_t iu = static_cast<size_t>(v) * w + (u + 1 < w ? u + 1 : u - 1);
      const size_t iv = static_cast<size_t>(v + 1 < h ? v + 1 : v - 1) * w + u;
      const double du = std::hypot(nx_[iu] - nx_[i], ny_[iu] - ny_[i]);
      const double dv = std::hypot(nx_[iv] - nx_[i], ny_[iv] - ny_[i]);
      pixel_angle_[i] = static_cast<float>(std::sqrt(du * dv));
    }
  }
}

namespace {

struct Hit {
  double s = 1e300;  // ray parameter (V depth)
  double along = 0;
  int wall = -1;
};

// Exact intersection of the horizontal ray C + s * d with a wall segment; false if it misses.
inline bool HitWall(const WallSegment& w, const Eigen::Vector2d& c, const Eigen::Vector2d& d, Hit* hit) {
  const double dn = w.axis == 0 ? d.x() : d.y();
  if (std::abs(dn) < 1e-12) return false;
  const double s = (w.coord - (w.axis == 0 ? c.x() : c.y())) / dn;
  if (s <= 0) return false;
  const double along = (w.axis == 0 ? c.y() : c.x()) + s * (w.axis == 0 ? d.y() : d.x());
  const double eps = 1e-6;
  if (along < w.from - eps || along > w.to + eps) return false;
  hit->s = s;
  hit->along = along;
  return true;
}

inline float NoiseSample(uint64_t seed, uint64_t index) {
  const uint64_t h = Mix64(seed ^ (index * 0xD1B54A32D192ED03ULL));
  // Sum of four 16-bit uniforms: mean 2, variance 4/12 -> unit variance after scaling.
  const double sum = ((h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48)) / 65536.0;
  return static_cast<float>((sum - 2.0) * 1.7320508075688772);
}

}  // namespace

cv::Mat Render(const World& world, const CameraRays& rays, const Rigid3d& world_from_cam,
               const RenderOptions& options) {
  const PinholeCamera& camera = rays.camera();
  const int width = camera.width, height = camera.height;
  const Eigen::Matrix3d world_from_cam_r = world_from_cam.rotation.toRotationMatrix();
  const Eigen::Vector3d c = world_from_cam.translation;
  // Upright frame V: z_V the horizontal part of the optical axis, y_V straight down.
  Eigen::Vector3d forward = world_from_cam_r.col(2);
  forward.z() = 0;
  forward.normalize();
  const Eigen::Vector3d y_v(0, 0, -1);
  const Eigen::Vector3d x_v = y_v.cross(forward);
  Eigen::Matrix3d world_from_v;
  world_from_v << x_v, y_v, forward;
  const Eigen::Matrix3d v_from_cam = world_from_v.transpose() * world_from_cam_r;
  const float r00 = v_from_cam(0, 0), r01 = v_from_cam(0, 1), r02 = v_from_cam(0, 2);
  const float r10 = v_from_cam(1, 0), r11 = v_from_cam(1, 1), r12 = v_from_cam(1, 2);
  const float r20 = v_from_cam(2, 0), r21 = v_from_cam(2, 1), r22 = v_from_cam(2, 2);

  // Pass 1: each pixel's ray in V as (xn, yn, 1); the xn range for the wall fan.
  const size_t n = static_cast<size_t>(width) * height;
  std::vector<float> xs(n), ys(n);
  float x_min = 1e30f, x_max = -1e30f;
  const float* nx = rays.nx().data();
  const float* ny = rays.ny().data();
  for (size_t i = 0; i < n; ++i) {
    const float z = r20 * nx[i] + r21 * ny[i] + r22;
    const float x = (r00 * nx[i] + r01 * ny[i] + r02) / z;
    xs[i] = x;
    ys[i] = (r10 * nx[i] + r11 * ny[i] + r12) / z;
    x_min = std::min(x_min, x);
    x_max = std::max(x_max, x);
  }
  // Pass 2: the fan, two rays per pixel column.
  const int fan = 2 * width + 1;
  const double dx = (x_max - x_min) / (fan - 1) + 1e-12;
  const Eigen::Vector2d c2(c.x(), c.y());
  const Eigen::Vector2d xv2(x_v.x(), x_v.y()), fv2(forward.x(), forward.y());
  std::vector<int> fan_wall(fan);
  for (int k = 0; k < fan; ++k) fan_wall[k] = world.plan.Cast(c2, fv2 + (x_min + k * dx) * xv2);

  // Pass 3: shade.
  const double cz = c.z(), wall_h = world.wall_height;
  const double floor_u0 = world.plan.min_x(), floor_v0 = world.plan.min_y();
  const auto& walls = world.plan.walls();
  const float* pixel_angle = rays.pixel_angle().data();
  cv::Mat image(height, width, CV_32F);
  for (int row = 0; row < height; ++row) {
    float* out = image.ptr<float>(row);
    for (int col = 0; col < width; ++col) {
      const size_t i = static_cast<size_t>(row) * width + col;
      const double xn = xs[i], yn = ys[i], sigma = pixel_angle[i];
      const Eigen::Vector2d d = fv2 + xn * xv2;
      const double f = (xn - x_min) / dx;
      const int k0 = std::clamp(static_cast<int>(f), 0, fan - 1), k1 = std::min(fan - 1, k0 + 1);
      Hit best;
      for (int w : {fan_wall[k0], fan_wall[k1]}) {
        Hit h;
        if (w >= 0 && (best.wall != w) && HitWall(walls[w], c2, d, &h) && h.s < best.s) {
          best = h;
          best.wall = w;
        }
      }
      const double ray_norm2 = 1.0 + xn * xn + yn * yn;
      auto plane_value = [&](bool is_floor) {
        const double s = is_floor ? cz / yn : (wall_h - cz) / -yn;
        const double px = c.x() + s * d.x(), py = c.y() + s * d.y();
        // The footprint's long side, halved (the short side s sigma |ray| is always smaller here).
        const double footprint = 0.5 * s * sigma * ray_norm2 / std::abs(yn);
        return (is_floor ? world.floor : world.ceiling).Sample(px - floor_u0, py - floor_v0, footprint);
      };
      double value;
      if (best.wall < 0) {
        value = yn > 0 ? plane_value(true) : plane_value(false);
      } else {
        const WallSegment& w = walls[best.wall];
        const double z = cz - best.s * yn;
        const double z_per_px = best.s * sigma;
        // Coverage of the wall in this pixel: anti-aliases the floor and ceiling edges.
        const double below = std::clamp(0.5 - z / z_per_px, 0.0, 1.0);
        const double above = std::clamp(0.5 + (z - wall_h) / z_per_px, 0.0, 1.0);
        const double wall_weight = 1.0 - below - above;
        value = 0.0;
        if (wall_weight > 0) {
          const double dn = std::abs(w.axis == 0 ? d.x() : d.y());
          const double along_px = best.s * sigma * d.squaredNorm() / std::max(dn, 1e-9);
          const double footprint = std::max(z_per_px, 0.5 * along_px);
          value += wall_weight * world.wall_textures[w.texture].Sample(w.U(best.along), wall_h - std::clamp(z, 0.0, wall_h), footprint);
        }
        if (below > 0) value += below * plane_value(true);
        if (above > 0) value += above * plane_value(false);
      }
      out[col] = static_cast<float>(value);
    }
  }
  if (options.blur_px >= 1.5) {
    const int k = static_cast<int>(std::lround(options.blur_px)) | 1;  // odd: centred on the pixel
    cv::blur(image, image, cv::Size(k, 1), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  }
  cv::Mat result(height, width, CV_8U);
  const float gain = static_cast<float>(options.gain), sigma_noise = static_cast<float>(options.noise_sigma);
  for (int row = 0; row < height; ++row) {
    const float* in = image.ptr<float>(row);
    uint8_t* out = result.ptr<uint8_t>(row);
    for (int col = 0; col < width; ++col) {
      const uint64_t index = static_cast<uint64_t>(row) * width + col;
      const float noise = sigma_noise > 0 ? sigma_noise * NoiseSample(options.noise_seed, index) : 0.0f;
      out[col] = cv::saturate_cast<uint8_t>(gain * in[col] + noise);
    }
  }
  return result;
}

}  // namespace vismap::synth
