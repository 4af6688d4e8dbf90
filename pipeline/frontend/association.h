// Map-point association (thesis §4.2.2.1): map points are reprojected into the current image
// (Eq. 4.7); those inside are searched for among the interest points near the prediction,
// by ZMSSD against the point's stored patch (Eq. 3.7) or by SURF descriptor distance.
// Each image point is claimed by at most one map point (the best score wins).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "pipeline/features/corners.h"
#include "pipeline/frontend/map.h"

namespace vismap::frontend {

struct ProjectedPoint {
  MapPointId id;
  Eigen::Vector2d pixel;  // predicted measured (distorted) pixel
};

// Projects `ids` with cam_from_world; keeps those in front and at least `border` px inside.
std::vector<ProjectedPoint> ProjectPoints(const Map& map, const std::vector<MapPointId>& ids,
                                          const Rigid3d& cam_from_world, const PinholeCamera& camera,
                                          double border);

// A uniform grid over image points for radius queries; candidate order is index order.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector2d>& points, int width, int height, int cell = 16);
  // Indices of the points within `radius` of `centre`, ascending.
  std::vector<int> Near(const Eigen::Vector2d& centre, double radius) const;
  // Calls visit(index) for each of them without collecting them, in cell order (not
  // ascending: callers that keep a best one break ties by the lower index themselves).
  template <typename Visit>
  void ForEachNear(const Eigen::Vector2d& centre, double radius, Visit&& visit) const;

 private:
  // The points by cell (row-major cells, ascending index within a cell), each with its index:
  // a row of cells is one contiguous range, read in order.
  struct Entry {
    Eigen::Vector2d point;
    int index;
  };
  int cell_, cols_, rows_;
  std::vector<int> cell_begin_;  // cell c's entries are [cell_begin_[c], cell_begin_[c + 1])
  std::vector<Entry> entries_;
};

template <typename Visit>
void PointGrid::ForEachNear(const Eigen::Vector2d& c, double radius, Visit&& visit) const {
  const int x0 = std::clamp(static_cast<int>(std::floor((c.x() - radius) / cell_)), 0, cols_ - 1);
  const int x1 = std::clamp(static_cast<int>(std::floor((c.x() + radius) / cell_)), 0, cols_ - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor((c.y() - radius) / cell_)), 0, rows_ - 1);
  const int y1 = std::clamp(static_cast<int>(std::floor((c.y() + radius) / cell_)), 0, rows_ - 1);
  const double r2 = radius * radius;
  for (int y = y0; y <= y1; ++y) {
    const size_t row = static_cast<size_t>(y) * cols_;
    for (int k = cell_begin_[row + x0], end = cell_begin_[row + x1 + 1]; k < end; ++k) {
      const Entry& e = entries_[k];
      if ((e.point - c).squaredNorm() <= r2) visit(e.index);
    }
  }
}

struct Association {
  MapPointId id;
  Eigen::Vector2d pixel;  // the matched interest point, measured pixel
  double score = 0.0;     // ZMSSD or descriptor distance
  int feature = -1;       // index of the matched corner / SURF keypoint
};

// Keeps, for every claimed feature, the association with the lowest score (ties: the first);
// the result is sorted by map point id.
std::vector<Association> UniqueByFeature(const std::vector<Association>& all);

// Patch association against the corners of `image` (corners' pixels in `corner_pixels`).
std::vector<Association> AssociateByPatches(const Map& map, const std::vector<ProjectedPoint>& projected,
                                            const cv::Mat& image,
                                            const std::vector<Eigen::Vector2d>& corner_pixels,
                                            const PointGrid& grid, double radius_px, double max_mean_zmssd);

// SURF association: nearest descriptor (row i of `descriptors` belongs to `pixels[i]`, the
// points `grid` was built on) within the radius, with an absolute bound and Lowe's ratio
// against the second nearest there. Each point's search on up to `threads` threads: the same
// associations for any count.
std::vector<Association> AssociateBySurf(const Map& map, const std::vector<ProjectedPoint>& projected,
                                         const std::vector<Eigen::Vector2d>& pixels,
                                         const cv::Mat& descriptors, const PointGrid& grid, double radius_px,
                                         double max_distance, double ratio, int threads = 1);

// Level-0 pixels of corners.
std::vector<Eigen::Vector2d> CornerPixels(const std::vector<features::Corner>& corners);

}  // namespace vismap::frontend
