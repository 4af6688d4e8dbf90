// Error statistics of an aligned estimate: ATE (Rawseeds: mean and std with N−1; also RMSE,
// median, max), RPE from a Rawseeds .relations file, RPE per distance as the KITTI devkit,
// and the error histogram.
#pragma once

#include <string>
#include <vector>

#include "evaluation/association.h"
#include "pipeline/core/config.h"

namespace vismap {

struct ErrorStats {
  int count = 0;
  double mean = 0.0, std = 0.0, rmse = 0.0, median = 0.0, min = 0.0, max = 0.0;
};

// std uses N−1 as the Rawseeds toolkit (0 for fewer than 2 values).
ErrorStats ComputeStats(const std::vector<double>& errors);

struct Histogram {
  std::vector<double> edges;  // bins + 1 edges from 0 to max
  std::vector<int> counts;
};
Histogram ComputeHistogram(const std::vector<double>& values, int bins);

// One relation of a Rawseeds .relations file: the planar motion from t1 to t2 in the frame at t1.
struct Relation {
  double t1 = 0.0, t2 = 0.0;  // either order (the Bicocca file has t2 < t1 pairs)
  double dx = 0.0, dy = 0.0, dyaw = 0.0;
};
// Reads "t1 t2 x y z roll pitch yaw" lines; InputError with file:line.
std::vector<Relation> ReadRelations(const std::string& path);

struct RelationRpe {
  int pairs = 0;         // relations evaluated
  int skipped = 0;       // outside the estimate's span or the time window
  // The file mixes short steps with long-range pairs (t1, t2 minutes apart), so the RMS is
  // dominated by global drift; the median shows the local accuracy.
  double trans_rms = 0.0, trans_mean = 0.0, trans_median = 0.0;  // m
  double rot_rms_deg = 0.0, rot_mean_deg = 0.0, rot_median_deg = 0.0;
};
// `estimate` is planar and already aligned; errors as inv(gt_ij)·est_ij (Rawseeds toolkit).
RelationRpe ComputeRelationRpe(const Trajectory& estimate, const std::vector<Relation>& relations,
                               double t_start, double t_end);

struct SegmentRpe {
  double length = 0.0;
  int count = 0;
  double trans_pct = 0.0;         // mean translation error / length, %
  double rot_deg_per_m = 0.0;     // mean rotation error / length
};
struct KittiRpe {
  std::vector<SegmentRpe> segments;
  int count = 0;
  double trans_pct = 0.0, rot_deg_per_m = 0.0;  // over all segments, as the devkit averages
};
// Over the matched sequence (gt and aligned est poses at the same times); first frames every
// `step` samples, as the KITTI odometry devkit (evaluate_odometry.cpp).
KittiRpe ComputeKittiRpe(const std::vector<Match>& matches, const std::vector<double>& lengths, int step = 10);

Json ToJson(const ErrorStats& s);

}  // namespace vismap
