#include "pipeline/frontend/association.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "pipeline/core/parallel_slices.h"
#include "pipeline/features/descriptor_distance.h"
#include "pipeline/features/patch.h"

namespace vismap::frontend {

std::vector<ProjectedPoint> ProjectPoints(const Map& map, const std::vector<MapPointId>& ids,
                                          const Rigid3d& cam_from_world, const PinholeCamera& camera,
                                          double border) {
  std::vector<ProjectedPoint> out;
  out.reserve(ids.size());
  for (MapPointId id : ids) {
    const Eigen::Vector3d p = cam_from_world * map.point(id).position_in_world;
    if (p.z() < 0.05) continue;
    const Eigen::Vector2d px = camera.Project(p);
    if (!camera.InImage(px, border)) continue;
    out.push_back({id, px});
  }
  return out;
}

PointGrid::PointGrid(const std::vector<Eigen::Vector2d>& points, int width, int height, int cell)
    : cell_(cell),
      cols_(std::max(1, (width + cell - 1) / cell)),
      rows_(std::max(1, (height + cell - 1) / cell)),
      cell_begin_(static_cast<size_t>(cols_) * rows_ + 1, 0) {
  // A counting sort by cell, stable: within a cell the points stay in index order.
  std::vector<int> cell_of(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const int cx = std::clamp(static_cast<int>(points[i].x() / cell_), 0, cols_ - 1);
    const int cy = std::clamp(static_cast<int>(points[i].y() / cell_), 0, rows_ - 1);
    cell_of[i] = cy * cols_ + cx;
    ++cell_begin_[cell_of[i] + 1];
  }
  for (size_t c = 1; c < cell_begin_.size(); ++c) cell_begin_[c] += cell_begin_[c - 1];
  entries_.resize(points.size());
  std::vector<int> fill(cell_begin_.begin(), cell_begin_.end() - 1);
  for (size_t i = 0; i < points.size(); ++i) entries_[fill[cell_of[i]]++] = {points[i], static_cast<int>(i)};
}

std::vector<int> PointGrid::Near(const Eigen::Vector2d& c, double radius) const {
  std::vector<int> out;
  ForEachNear(c, radius, [&out](int i) { out.push_back(i); });
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Association> UniqueByFeature(const std::vector<Association>& all) {
  std::map<int, Association> best;
  for (const Association& a : all) {
    auto it = best.find(a.feature);
    if (it == best.end() || a.score < it->second.score) best[a.feature] = a;
  }
  std::vector<Association> out;
  for (const auto& [feature, a] : best) out.push_back(a);
  std::sort(out.begin(), out.end(), [](const Association& a, const Association& b) { return a.id < b.id; });
  return out;
}

std::vector<Association> AssociateByPatches(const Map& map, const std::vector<ProjectedPoint>& projected,
                                            const cv::Mat& image,
                                            const std::vector<Eigen::Vector2d>& corner_pixels,
                                            const PointGrid& grid, double radius_px, double max_mean_zmssd) {
  std::vector<Association> all;
  features::Patch templ;
  for (const ProjectedPoint& pp : projected) {
    const MapPoint& mp = map.point(pp.id);
    const int n = static_cast<int>(std::lround(std::sqrt(static_cast<double>(mp.patch.size()))));
    if (n == 0 || static_cast<size_t>(n * n) != mp.patch.size()) continue;
    templ.size = n;
    templ.values.assign(mp.patch.begin(), mp.patch.end());
    double sum = 0.0;
    for (float v : templ.values) sum += v;
    templ.mean = static_cast<float>(sum / templ.values.size());
    double best = std::numeric_limits<double>::infinity();
    int best_index = -1;
    // Cell order without collecting and sorting the candidates; ties to the lower index.
    grid.ForEachNear(pp.pixel, radius_px, [&](int i) {
      const Eigen::Vector2d& c = corner_pixels[i];
      const float d = features::ZmssdAt(image, templ, static_cast<int>(std::lround(c.x())),
                                        static_cast<int>(std::lround(c.y())));
      if (d < best || (d == best && i < best_index)) {
        best = d;
        best_index = i;
      }
    });
    if (best_index >= 0 && best / (n * n) < max_mean_zmssd) {
      all.push_back({pp.id, corner_pixels[best_index], best, best_index});
    }
  }
  return UniqueByFeature(all);
}

std::vector<Association> AssociateBySurf(const Map& map, const std::vector<ProjectedPoint>& projected,
                                         const std::vector<Eigen::Vector2d>& pixels,
                                         const cv::Mat& descriptors, const PointGrid& grid, double radius_px,
                                         double max_distance, double ratio, int threads) {
  const int dims = descriptors.cols;
  // Each point's nearest corner depends on that point alone: found in any order, on any thread,
  // then gathered in the points' order (the serial loop's `all`, hence the same result).
  std::vector<Association> found(projected.size());
  std::vector<const MapPoint*> points(projected.size());  // looked up here: Map::point may throw
  for (size_t k = 0; k < projected.size(); ++k) points[k] = &map.point(projected[k].id);
  auto search = [&](size_t k) {
    const ProjectedPoint& pp = projected[k];
    const MapPoint& mp = *points[k];
    if (static_cast<int>(mp.descriptor.size()) != dims || dims == 0) return;
    // Squared distances (float, vectorized) while searching; the tests on the distances.
    float best2 = std::numeric_limits<float>::infinity(), second2 = best2;
    int best_index = -1;
    grid.ForEachNear(pp.pixel, radius_px, [&](int i) {
      const float d2 = features::SquaredL2(descriptors.ptr<float>(i), mp.descriptor.data(), dims);
      if (d2 < best2 || (d2 == best2 && i < best_index)) {  // ties: the lower index, as in index order
        second2 = best2;
        best2 = d2;
        best_index = i;
      } else if (d2 < second2) {
        second2 = d2;
      }
    });
    const double best = std::sqrt(static_cast<double>(best2)),
                 second = std::sqrt(static_cast<double>(second2));
    if (best_index < 0 || best > max_distance || (std::isfinite(second) && best > ratio * second)) return;
    found[k] = {pp.id, pixels[best_index], best, best_index};
  };
  // A coarse pass's search (80-240 px, hundreds of corners a point) is worth the threads; chunks
  // in turn because the corners' density varies across the image.
  constexpr size_t kPointsPerChunk = 32;
  ForChunksInTurn(projected.size(), kPointsPerChunk, projected.size() >= 4 * kPointsPerChunk ? threads : 1,
                  [&](size_t begin, size_t end) {
                    for (size_t k = begin; k < end; ++k) search(k);
                  });
  std::vector<Association> all;
  for (const Association& a : found)
    if (a.feature >= 0) all.push_back(a);
  return UniqueByFeature(all);
}

std::vector<Eigen::Vector2d> CornerPixels(const std::vector<features::Corner>& corners) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(corners.size());
  for (const features::Corner& c : corners) out.emplace_back(c.x, c.y);
  return out;
}

}  // namespace vismap::frontend
