// The evaluation itself, without files (thesis §6.1; Rawseeds Metrics Computation Toolkit):
//  1. optional plane fit of the estimated centres, the estimate expressed in the plane
//     (headings from the camera's forward axis projected onto it);
//  2. interpolation of the estimate at the ground-truth times inside its span;
//  3. closed-form least-squares alignment (SE(2), SE(3), Sim(3) or none) of the positions;
//  4. ATE statistics, lengths over the matched part, RPE, histogram.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "evaluation/alignment.h"
#include "evaluation/association.h"
#include "evaluation/metrics.h"
#include "evaluation/plane_fit.h"
#include "evaluation/trajectory.h"

namespace vismap {

struct EvaluateOptions {
  AlignmentMode align = AlignmentMode::kSe2;
  bool plane_fit = false;
  AssociationOptions association;
  std::vector<double> rpe_lengths = {100, 200, 300, 400, 500, 600, 700, 800};
  int histogram_bins = 20;
  // Lengths are summed over stretches of matched samples; a time gap longer than this between
  // consecutive matches starts a new stretch (-GROUNDTRUTH.csv has two intervals ~20 min apart,
  // -GT-extended.csv gaps of up to 11 s that the robot drove straight through).
  double length_max_gap_s = 30.0;
  // Axis of the estimate's body frame that points forward (for headings after a plane fit):
  // optical camera frames look along z.
  Eigen::Vector3d est_forward_axis = Eigen::Vector3d::UnitZ();
  // Axis of the estimate's body frame that points up (to orient the fitted plane): -y for
  // optical camera frames (y points down).
  Eigen::Vector3d est_up_axis = -Eigen::Vector3d::UnitY();
};

struct EvaluationResult {
  Association association;                 // matches hold the ALIGNED estimate
  std::vector<double> errors;              // per match: |gt − aligned est| (xy only for planar GT)
  ErrorStats ate;
  double length_gt = 0.0, length_est = 0.0;
  int length_stretches = 0;                // continuous stretches the lengths are summed over
  std::optional<PlaneFit> plane;           // when the estimate is 3-D
  Sim3d gt_from_est;                       // the alignment found
  Trajectory aligned_estimate;             // the whole estimate, transformed like the matches
  std::optional<RelationRpe> relation_rpe;
  std::optional<KittiRpe> kitti_rpe;
  Histogram histogram;
  std::vector<std::string> notes;          // what was decided on the way (written into metrics)
  std::vector<std::string> warnings;       // what makes the figures doubtful (metrics + stderr)
};

// Throws InputError when fewer than 3 samples match or the time spans do not overlap.
EvaluationResult Evaluate(const Trajectory& estimate, const Trajectory& ground_truth,
                          const EvaluateOptions& options, const std::vector<Relation>* relations = nullptr);

// The estimate expressed in its fitted plane: planar, headings from the forward axis.
Trajectory ProjectToPlane(const Trajectory& estimate, const PlaneFit& plane, const Eigen::Vector3d& forward_axis);

}  // namespace vismap
