#include "datasets/synth/floorplan.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"

namespace vismap::synth {

double WallSegment::U(double along) const {
  // Facing the wall (looking along -normal), "right" is (-n_y, n_x) in the plane.
  const Eigen::Vector2d n = Normal();
  const Eigen::Vector2d right(-n.y(), n.x());
  const double sign = axis == 0 ? right.y() : right.x();
  return sign > 0 ? along - from : to - along;
}

Eigen::Vector2d WallSegment::Normal() const {
  return axis == 0 ? Eigen::Vector2d(normal_sign, 0) : Eigen::Vector2d(0, normal_sign);
}

Eigen::Vector2d WallSegment::Start() const {
  const double along = U(from) == 0.0 ? from : to;
  return axis == 0 ? Eigen::Vector2d(coord, along) : Eigen::Vector2d(along, coord);
}

Eigen::Vector2d WallSegment::End() const {
  const double along = U(from) == 0.0 ? to : from;
  return axis == 0 ? Eigen::Vector2d(coord, along) : Eigen::Vector2d(along, coord);
}

FloorPlan::FloorPlan(const std::vector<Rect>& free_rects, double cell) : cell_(cell) {
  VISMAP_CHECK(!free_rects.empty() && cell > 0, "empty floor plan");
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Rect& r : free_rects) {
    x0 = std::min(x0, r.x0);
    y0 = std::min(y0, r.y0);
    x1 = std::max(x1, r.x1);
    y1 = std::max(y1, r.y1);
  }
  // One solid cell of margin all around.
  origin_ = Eigen::Vector2d(x0 - cell, y0 - cell);
  nx_ = static_cast<int>(std::lround((x1 - x0) / cell)) + 2;
  ny_ = static_cast<int>(std::lround((y1 - y0) / cell)) + 2;
  free_.assign(static_cast<size_t>(nx_) * ny_, 0);
  for (const Rect& r : free_rects) {
    const int ix0 = static_cast<int>(std::lround((r.x0 - origin_.x()) / cell));
    const int ix1 = static_cast<int>(std::lround((r.x1 - origin_.x()) / cell));
    const int iy0 = static_cast<int>(std::lround((r.y0 - origin_.y()) / cell));
    const int iy1 = static_cast<int>(std::lround((r.y1 - origin_.y()) / cell));
    for (int iy = iy0; iy < iy1; ++iy)
      for (int ix = ix0; ix < ix1; ++ix) free_[static_cast<size_t>(iy) * nx_ + ix] = 1;
  }
  ExtractWalls();
}

void FloorPlan::ExtractWalls() {
  vertical_edge_wall_.assign(static_cast<size_t>(nx_ + 1) * ny_, -1);
  horizontal_edge_wall_.assign(static_cast<size_t>(nx_) * (ny_ + 1), -1);
  // axis 0: walls x = const between cells (line - 1, i) and (line, i); axis 1: y = const.
  for (int axis = 0; axis < 2; ++axis) {
    const int lines = axis == 0 ? nx_ : ny_, cells = axis == 0 ? ny_ : nx_;
    const double line_origin = axis == 0 ? origin_.x() : origin_.y();
    const double cell_origin = axis == 0 ? origin_.y() : origin_.x();
    for (int line = 0; line <= lines; ++line) {
      int current = -1, current_side = 0;
      for (int i = 0; i < cells; ++i) {
        const bool before = axis == 0 ? FreeCell(line - 1, i) : FreeCell(i, line - 1);
        const bool after = axis == 0 ? FreeCell(line, i) : FreeCell(i, line);
        // Runs of boundary edges with the free space on the same side form one wall.
        const int side = before == after ? 0 : (after ? 1 : -1);
        if (side == 0) {
          current = -1;
          current_side = 0;
          continue;
        }
        if (side != current_side) {
          WallSegment w;
          w.axis = axis;
          w.coord = line_origin + line * cell_;
          w.from = cell_origin + i * cell_;
          w.normal_sign = side;
          walls_.push_back(w);
          current = static_cast<int>(walls_.size()) - 1;
          current_side = side;
        }
        walls_[current].to = cell_origin + (i + 1) * cell_;
        if (axis == 0)
          vertical_edge_wall_[static_cast<size_t>(i) * (nx_ + 1) + line] = current;
        else
          horizontal_edge_wall_[static_cast<size_t>(line) * nx_ + i] = current;
      }
    }
  }
}

bool FloorPlan::IsFree(double x, double y) const {
  return FreeCell(static_cast<int>(std::floor((x - origin_.x()) / cell_)),
                  static_cast<int>(std::floor((y - origin_.y()) / cell_)));
}

int FloorPlan::Cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction) const {
  const double gx = (origin.x() - origin_.x()) / cell_, gy = (origin.y() - origin_.y()) / cell_;
  int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
  if (!FreeCell(ix, iy)) return -1;
  const int step_x = direction.x() > 0 ? 1 : -1, step_y = direction.y() > 0 ? 1 : -1;
  const double inf = 1e300;
  const double delta_x = direction.x() != 0 ? std::abs(1.0 / direction.x()) : inf;
  const double delta_y = direction.y() != 0 ? std::abs(1.0 / direction.y()) : inf;
  double next_x = direction.x() != 0 ? (step_x > 0 ? (ix + 1 - gx) : (gx - ix)) * delta_x : inf;
  double next_y = direction.y() != 0 ? (step_y > 0 ? (iy + 1 - gy) : (gy - iy)) * delta_y : inf;
  for (int guard = 0; guard < 4 * (nx_ + ny_); ++guard) {
    if (next_x < next_y) {
      const int edge_x = step_x > 0 ? ix + 1 : ix;
      ix += step_x;
      next_x += delta_x;
      if (!FreeCell(ix, iy)) return vertical_edge_wall_[static_cast<size_t>(iy) * (nx_ + 1) + edge_x];
    } else {
      const int edge_y = step_y > 0 ? iy + 1 : iy;
      iy += step_y;
      next_y += delta_y;
      if (!FreeCell(ix, iy)) return horizontal_edge_wall_[static_cast<size_t>(edge_y) * nx_ + ix];
    }
  }
  return -1;
}

Json FloorPlan::ToJson() const {
  Json walls = Json::array();
  for (const WallSegment& w : walls_) {
    const Eigen::Vector2d a = w.Start(), b = w.End();
    walls.push_back({{"x0", a.x()},
                     {"y0", a.y()},
                     {"x1", b.x()},
                     {"y1", b.y()},
                     {"normal", {w.Normal().x(), w.Normal().y()}},
                     {"texture", w.texture}});
  }
  return Json{{"frame", "building (x, y in metres, z up); walls run from floor to ceiling"},
              {"cell_m", cell_},
              {"bounds", {min_x(), min_y(), max_x(), max_y()}},
              {"walls", walls}};
}

void FloorPlan::WritePng(const std::string& path, const std::vector<Eigen::Vector2d>& trajectory,
                         double px_per_m) const {
  const int width = static_cast<int>(std::ceil((max_x() - min_x()) * px_per_m)) + 1;
  const int height = static_cast<int>(std::ceil((max_y() - min_y()) * px_per_m)) + 1;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(200, 200, 200));
  auto to_px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() - min_x()) * px_per_m)),
                     height - 1 - static_cast<int>(std::lround((p.y() - min_y()) * px_per_m)));
  };
  for (int iy = 0; iy < ny_; ++iy)
    for (int ix = 0; ix < nx_; ++ix)
      if (FreeCell(ix, iy)) {
        const Eigen::Vector2d a = origin_ + cell_ * Eigen::Vector2d(ix, iy);
        cv::rectangle(image, to_px(a), to_px(a + Eigen::Vector2d(cell_, cell_)), cv::Scalar(255, 255, 255),
                      cv::FILLED);
      }
  for (const WallSegment& w : walls_)
    cv::line(image, to_px(w.Start()), to_px(w.End()), cv::Scalar(0, 0, 0), 2);
  for (size_t i = 1; i < trajectory.size(); ++i)
    cv::line(image, to_px(trajectory[i - 1]), to_px(trajectory[i]), cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  std::vector<uint8_t> png;
  VISMAP_CHECK(cv::imencode(".png", image, png), "PNG encoding of the floor plan failed");
  AtomicWriteFile(path, std::string(png.begin(), png.end()));  // InputError on a full disk
}

}  // namespace vismap::synth
