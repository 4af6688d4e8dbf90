#include "evaluation/metrics.h"

#include <algorithm>
#include <cmath>

#include "pipeline/core/errors.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/robust.h"
#include "pipeline/core/text_table.h"

namespace vismap {

ErrorStats ComputeStats(const std::vector<double>& e) {
  ErrorStats s;
  s.count = static_cast<int>(e.size());
  if (e.empty()) return s;
  double sum = 0.0, sum_sq = 0.0;
  s.min = e[0];
  s.max = e[0];
  for (double v : e) {
    sum += v;
    sum_sq += v * v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  const double n = static_cast<double>(e.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  if (e.size() > 1) {
    double var = 0.0;
    for (double v : e) var += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(var / (n - 1.0));
  }
  s.median = Median(e);
  return s;
}

Histogram ComputeHistogram(const std::vector<double>& values, int bins) {
  Histogram h;
  if (bins < 1) bins = 1;
  double max = 0.0;
  for (double v : values) max = std::max(max, v);
  if (max <= 0.0) max = 1.0;
  for (int i = 0; i <= bins; ++i) h.edges.push_back(max * i / bins);
  h.counts.assign(bins, 0);
  for (double v : values) {
    int b = static_cast<int>(v / max * bins);
    h.counts[std::min(std::max(b, 0), bins - 1)]++;
  }
  return h;
}

std::vector<Relation> ReadRelations(const std::string& path) {
  TextTableOptions o;
  o.columns = {8};
  const TextTable table = ReadTextTable(path, o);
  std::vector<Relation> relations;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const auto& r = table.rows[i];
    // The real Bicocca file holds pairs with t2 < t1 (motion back in time): valid as they are.
    relations.push_back({r[0], r[1], r[2], r[3], r[7]});
  }
  return relations;
}

RelationRpe ComputeRelationRpe(const Trajectory& est, const std::vector<Relation>& relations, double t_start,
                               double t_end) {
  RelationRpe out;
  std::vector<double> trans, rot;
  size_t hint = 0;
  for (const Relation& rel : relations) {
    const double lo = std::min(rel.t1, rel.t2), hi = std::max(rel.t1, rel.t2);
    if (est.empty() || lo < std::max(t_start, est.t_begin()) || hi > std::min(t_end, est.t_end())) {
      ++out.skipped;
      continue;
    }
    const PoseSample a = InterpolatePose(est, rel.t1, &hint);
    const PoseSample b = InterpolatePose(est, rel.t2, &hint);
    // est_ij in the frame at t1.
    const double c = std::cos(a.heading), s = std::sin(a.heading);
    const Eigen::Vector2d d = (b.position - a.position).head<2>();
    const Eigen::Vector2d est_t(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
    const double est_yaw = b.heading - a.heading;
    // inv(gt_ij) * est_ij: translation R(-yaw_gt)(t_est - t_gt) has the norm |t_est - t_gt|.
    trans.push_back((est_t - Eigen::Vector2d(rel.dx, rel.dy)).norm());
    rot.push_back(std::abs(WrapAngle(est_yaw - rel.dyaw)) * 180.0 / M_PI);
  }
  out.pairs = static_cast<int>(trans.size());
  if (out.pairs == 0) return out;
  const ErrorStats ts = ComputeStats(trans), rs = ComputeStats(rot);
  out.trans_rms = ts.rmse;
  out.trans_mean = ts.mean;
  out.rot_rms_deg = rs.rmse;
  out.rot_mean_deg = rs.mean;
  out.trans_median = ts.median;
  out.rot_median_deg = rs.median;
  return out;
}

static Rigid3d PoseOf(const PoseSample& s) { return Rigid3d(s.rotation, s.position); }

KittiRpe ComputeKittiRpe(const std::vector<Match>& matches, const std::vector<double>& lengths, int step) {
  KittiRpe out;
  const size_t n = matches.size();
  std::vector<double> dist(n, 0.0);
  for (size_t i = 1; i < n; ++i) dist[i] = dist[i - 1] + (matches[i].gt.position - matches[i - 1].gt.position).norm();
  double all_t = 0.0, all_r = 0.0;
  for (double len : lengths) {
    SegmentRpe seg;
    seg.length = len;
    double sum_t = 0.0, sum_r = 0.0;
    size_t last = 0;
    for (size_t first = 0; first < n; first += static_cast<size_t>(std::max(step, 1))) {
      last = std::max(last, first);
      while (last < n && dist[last] <= dist[first] + len) ++last;  // devkit: first dist > dist[first] + len
      if (last >= n) break;
      const Rigid3d delta_gt = PoseOf(matches[first].gt).Inverse() * PoseOf(matches[last].gt);
      const Rigid3d delta_est = PoseOf(matches[first].est).Inverse() * PoseOf(matches[last].est);
      const Rigid3d error = delta_est.Inverse() * delta_gt;
      sum_t += error.translation.norm() / len;
      sum_r += RotationAngle(error.rotation.toRotationMatrix()) / len;
      ++seg.count;
    }
    if (seg.count > 0) {
      seg.trans_pct = 100.0 * sum_t / seg.count;
      seg.rot_deg_per_m = sum_r / seg.count * 180.0 / M_PI;
    }
    all_t += sum_t;
    all_r += sum_r;
    out.count += seg.count;
    out.segments.push_back(seg);
  }
  if (out.count > 0) {
    out.trans_pct = 100.0 * all_t / out.count;
    out.rot_deg_per_m = all_r / out.count * 180.0 / M_PI;
  }
  return out;
}

Json ToJson(const ErrorStats& s) {
  return Json{{"count", s.count}, {"mean", s.mean},     {"std", s.std}, {"rmse", s.rmse},
              {"median", s.median}, {"min", s.min}, {"max", s.max}, {"mean_plus_3std", s.mean + 3.0 * s.std}};
}

}  // namespace vismap
