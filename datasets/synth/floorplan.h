// The synthetic building's floor plan: free space as a union of axis-aligned rectangles on a
// fine occupancy grid, its boundary as wall segments (vertical planes from floor to ceiling),
// and exact ray casting through the grid (Amanatides & Woo, "A fast voxel traversal
// algorithm", 1987).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "pipeline/core/config.h"

namespace vismap::synth {

struct Rect {
  double x0, y0, x1, y1;
};

// An axis-aligned wall: the plane x = coord (axis 0) or y = coord (axis 1), spanning
// [from, to] along the other axis. `normal_sign` (+1/-1) says on which side of the plane the
// free space lies. The texture coordinate u [m] runs left to right for a viewer facing it.
struct WallSegment {
  int axis = 0;
  double coord = 0.0;
  double from = 0.0, to = 0.0;
  int normal_sign = 1;
  int texture = -1;  // index into the world's wall textures

  double Length() const { return to - from; }
  // Position along the wall -> u (0 at the viewer's left end).
  double U(double along) const;
  Eigen::Vector2d Start() const;  // the u = 0 end, in the plane
  Eigen::Vector2d End() const;
  Eigen::Vector2d Normal() const;  // into the free space
};

class FloorPlan {
 public:
  // `cell` is the grid resolution [m]; every rectangle edge must lie on it.
  FloorPlan(const std::vector<Rect>& free_rects, double cell);

  bool IsFree(double x, double y) const;
  const std::vector<WallSegment>& walls() const { return walls_; }
  std::vector<WallSegment>& mutable_walls() { return walls_; }
  // Bounds of the free space, [m].
  double min_x() const { return origin_.x(); }
  double min_y() const { return origin_.y(); }
  double max_x() const { return origin_.x() + nx_ * cell_; }
  double max_y() const { return origin_.y() + ny_ * cell_; }

  // First wall hit by the horizontal ray origin + s * direction (s > 0), or -1. The origin must
  // be in free space.
  int Cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction) const;

  Json ToJson() const;
  // A top view: free space white, walls black, `path` (x, y) drawn in red; 1 px = px_per_m.
  void WritePng(const std::string& path, const std::vector<Eigen::Vector2d>& trajectory,
                double px_per_m) const;

 private:
  bool FreeCell(int ix, int iy) const {
    return ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_ && free_[static_cast<size_t>(iy) * nx_ + ix];
  }
  void ExtractWalls();

  double cell_;
  Eigen::Vector2d origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<unsigned char> free_;
  std::vector<int> vertical_edge_wall_;    // (nx+1) * ny: edge at x = ix between (ix-1, iy), (ix, iy)
  std::vector<int> horizontal_edge_wall_;  // nx * (ny+1): edge at y = iy between (ix, iy-1), (ix, iy)
  std::vector<WallSegment> walls_;
};

}  // namespace vismap::synth
