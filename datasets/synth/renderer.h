// Per-pixel ray casting of the synthetic building into a distorted camera. Walls are vertical
// and floor and ceiling horizontal, so in an upright frame V at the camera centre every ray
// (xn, yn, 1) meets walls along the horizontal direction of (xn, 0, 1): walls are found once
// per frame by casting a fan of horizontal rays through the grid, and each pixel then
// intersects its candidate walls, the floor or the ceiling exactly. The ideal ray of every
// distorted pixel comes from a precomputed undistortion map, so the written Bouguet
// calibration is what the images obey.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "datasets/synth/floorplan.h"
#include "datasets/synth/texture.h"
#include "pipeline/core/camera.h"
#include "pipeline/core/geometry.h"

namespace vismap::synth {

struct World {
  FloorPlan plan;
  double wall_height = 2.8;
  std::vector<TexturePyramid> wall_textures;  // by WallSegment::texture
  TexturePyramid floor, ceiling;              // u = x - plan.min_x(), v = y - plan.min_y()
  std::vector<MarkerCorner> markers;

  explicit World(FloorPlan p) : plan(std::move(p)) {}
  // The 3-D position of a marker corner (building frame, z up).
  Eigen::Vector3d MarkerPoint(const MarkerCorner& m) const;
};

// The ideal ray (x, y, 1) and angular pixel size of every pixel of a distorted camera.
class CameraRays {
 public:
  explicit CameraRays(const PinholeCamera& camera);
  const PinholeCamera& camera() const { return camera_; }
  const std::vector<float>& nx() const { return nx_; }
  const std::vector<float>& ny() const { return ny_; }
  const std::vector<float>& pixel_angle() const { return pixel_angle_; }

 private:
  PinholeCamera camera_;
  std::vector<float> nx_, ny_, pixel_angle_;
};

struct RenderOptions {
  double gain = 1.0;          // exposure: multiplies the texture
  double noise_sigma = 1.5;   // sensor noise [grey levels]
  double blur_px = 0.0;       // horizontal motion blur length [px]; < 1.5 = none
  uint64_t noise_seed = 0;    // per frame and camera
};

// Renders the view of a camera at world_from_cam (optical frame) as 8-bit grey.
cv::Mat Render(const World& world, const CameraRays& rays, const Rigid3d& world_from_cam,
               const RenderOptions& options);

}  // namespace vismap::synth
