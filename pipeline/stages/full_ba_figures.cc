#include "pipeline/stages/full_ba_figures.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "evaluation/evaluate.h"
#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"

namespace vismap {

Json BeforeAfterErrors::ToJson() const {
  return Json{{"ate_mean_before_m", ate_mean_before_m},
              {"ate_mean_after_m", ate_mean_after_m},
              {"ate_rmse_before_m", ate_rmse_before_m},
              {"ate_rmse_after_m", ate_rmse_after_m},
              {"last_camera_error_before_m", last_camera_before_m},
              {"last_camera_error_after_m", last_camera_after_m},
              {"frame", frame}};
}

namespace {

using Path2d = std::vector<Eigen::Vector2d>;

Path2d Project(const Trajectory& t, int a, int b) {
  Path2d p;
  for (const PoseSample& s : t.samples) p.emplace_back(s.position[a], s.position[b]);
  return p;
}

void Draw(const std::vector<std::pair<Path2d, cv::Scalar>>& paths, const std::vector<std::string>& legend,
          const std::string& png_path) {
  constexpr int kSize = 900, kMargin = 40;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& [path, color] : paths) {
    for (const Eigen::Vector2d& q : path) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  const double extent = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-3});
  const double scale = (kSize - 2 * kMargin) / extent;
  auto pixel = [&](const Eigen::Vector2d& q) {
    return cv::Point(static_cast<int>(kMargin + (q.x() - lo.x()) * scale),
                     static_cast<int>(kSize - kMargin - (q.y() - lo.y()) * scale));
  };
  cv::Mat canvas(kSize, kSize, CV_8UC3, cv::Scalar(255, 255, 255));
  for (const auto& [path, color] : paths) {
    for (size_t i = 1; i < path.size(); ++i)
      cv::line(canvas, pixel(path[i - 1]), pixel(path[i]), color, 1, cv::LINE_AA);
    if (!path.empty()) cv::circle(canvas, pixel(path.back()), 8, color, 2, cv::LINE_AA);
  }
  for (size_t i = 0; i < legend.size(); ++i) {
    cv::putText(canvas, legend[i], cv::Point(10, 20 + 20 * static_cast<int>(i)), cv::FONT_HERSHEY_SIMPLEX,
                0.5, i < paths.size() ? paths[i].second : cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  char scale_text[64];
  std::snprintf(scale_text, sizeof(scale_text), "%.1f m across", extent);
  cv::putText(canvas, scale_text, cv::Point(10, kSize - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1);
  std::vector<uchar> png;
  if (!cv::imencode(".png", canvas, png)) ThrowInputError(png_path, 0, "cannot encode the figure as PNG");
  AtomicWriteFile(png_path, std::string(png.begin(), png.end()));
}

}  // namespace

std::optional<BeforeAfterErrors> CompareBeforeAfter(const Trajectory& before, const Trajectory& after,
                                                    const std::string& gt_path, const EvalOptions& eval,
                                                    const std::string& png_path) {
  const cv::Scalar grey(160, 160, 160), blue(200, 80, 0), green(0, 160, 0);
  if (gt_path.empty()) {
    Draw({{Project(before, 0, 2), blue}, {Project(after, 0, 2), green}},
         {"before loop correction (world x-z)", "after loop correction"}, png_path);
    return std::nullopt;
  }
  const Trajectory gt =
      ReadTrajectory(gt_path, TrajectoryReadOptions{eval.gt_format, eval.gt_times_path, eval.gt_rate_hz});
  BeforeAfterErrors e;
  const EvaluationResult b =
      EvaluateAgainstGroundTruth(before, gt, eval, "before loop correction", nullptr, &e.frame);
  const EvaluationResult a =
      EvaluateAgainstGroundTruth(after, gt, eval, "after loop correction", nullptr, &e.frame);
  e.ate_mean_before_m = b.ate.mean;
  e.ate_mean_after_m = a.ate.mean;
  e.ate_rmse_before_m = b.ate.rmse;
  e.ate_rmse_after_m = a.ate.rmse;
  e.last_camera_before_m = b.errors.empty() ? 0.0 : b.errors.back();
  e.last_camera_after_m = a.errors.empty() ? 0.0 : a.errors.back();
  // The two axes along which the ground truth extends most (x-y for a ground robot).
  std::array<double, 3> extent{};
  for (int k = 0; k < 3; ++k) {
    double lo = 1e300, hi = -1e300;
    for (const PoseSample& s : gt.samples) {
      lo = std::min(lo, s.position[k]);
      hi = std::max(hi, s.position[k]);
    }
    extent[k] = hi - lo;
  }
  const int drop = static_cast<int>(std::min_element(extent.begin(), extent.end()) - extent.begin());
  const int u = drop == 0 ? 1 : 0, v = drop == 2 ? 1 : 2;
  char line[3][128];
  std::snprintf(line[0], sizeof(line[0]), "ground truth (%s frame compared)", e.frame.c_str());
  std::snprintf(line[1], sizeof(line[1]), "before: mean ATE %.3f m, last camera %.3f m", e.ate_mean_before_m,
                e.last_camera_before_m);
  std::snprintf(line[2], sizeof(line[2]), "after: mean ATE %.3f m, last camera %.3f m", e.ate_mean_after_m,
                e.last_camera_after_m);
  Draw({{Project(gt, u, v), grey},
        {Project(b.aligned_estimate, u, v), blue},
        {Project(a.aligned_estimate, u, v), green}},
       {line[0], line[1], line[2]}, png_path);
  return e;
}

}  // namespace vismap
