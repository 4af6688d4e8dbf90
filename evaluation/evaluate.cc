#include "evaluation/evaluate.h"

#include <cmath>
#include <sstream>

#include "pipeline/core/errors.h"
#include "pipeline/core/geometry.h"

namespace vismap {

Trajectory ProjectToPlane(const Trajectory& est, const PlaneFit& plane, const Eigen::Vector3d& forward_axis) {
  Trajectory out;
  out.source = est.source;
  out.planar = true;
  for (const PoseSample& s : est.samples) {
    PoseSample p;
    p.t = s.t;
    const Eigen::Vector3d in_plane = plane.plane_from_world * (s.position - plane.centroid);
    p.position = {in_plane.x(), in_plane.y(), 0.0};
    const Eigen::Vector3d forward = plane.plane_from_world * (s.rotation * forward_axis);
    p.heading = std::atan2(forward.y(), forward.x());
    out.samples.push_back(p);
  }
  for (size_t i = 1; i < out.samples.size(); ++i)
    out.samples[i].heading = out.samples[i - 1].heading + WrapAngle(out.samples[i].heading - out.samples[i - 1].heading);
  for (auto& p : out.samples) p.rotation = HeadingRotation(p.heading);
  return out;
}

static PoseSample Transform(const Sim3d& t, const PoseSample& s, bool planar) {
  PoseSample out = s;
  out.position = t * s.position;
  out.rotation = (t.rotation * s.rotation).normalized();
  if (planar) {
    const Eigen::Matrix3d r = t.rotation.toRotationMatrix();
    out.heading = s.heading + std::atan2(r(1, 0), r(0, 0));
  }
  return out;
}

// Length of the estimate's own path between two times (its samples plus interpolated ends).
static double EstimateLengthBetween(const Trajectory& est, double t0, double t1) {
  if (est.empty() || t1 <= t0) return 0.0;
  size_t hint = 0;
  std::vector<Eigen::Vector3d> path{InterpolatePose(est, t0, &hint).position};
  for (const PoseSample& s : est.samples)
    if (s.t > t0 && s.t < t1) path.push_back(s.position);
  path.push_back(InterpolatePose(est, t1, &hint).position);
  return PathLength(path);
}

EvaluationResult Evaluate(const Trajectory& estimate_in, const Trajectory& gt, const EvaluateOptions& options,
                          const std::vector<Relation>* relations) {
  EvaluationResult r;
  if (estimate_in.empty()) throw InputError(estimate_in.source + ": estimate holds no poses");
  if (gt.empty()) throw InputError(gt.source + ": ground truth holds no poses");
  if (gt.size() < 2)
    throw InputError(gt.source + ": ground truth holds only 1 pose (at least 2 are needed to interpolate)");

  // The estimate as evaluated: the input itself, or (with a plane fit) its projection.
  Trajectory projected;
  const Trajectory* evaluated = &estimate_in;
  if (!estimate_in.planar) {
    std::vector<Eigen::Vector3d> centres;
    Eigen::Vector3d up = Eigen::Vector3d::Zero();
    for (const auto& s : estimate_in.samples) {
      centres.push_back(s.position);
      up += s.rotation * options.est_up_axis;
    }
    if (centres.size() >= 3) r.plane = FitPlane(centres, up);
    if (options.plane_fit) {
      if (!r.plane) throw InputError(estimate_in.source + ": plane fit needs at least 3 poses");
      projected = ProjectToPlane(estimate_in, *r.plane, options.est_forward_axis);
      evaluated = &projected;
      r.notes.push_back("estimate projected onto its fitted plane (normal oriented by the cameras' up axis)");
    }
  } else if (options.plane_fit) {
    r.notes.push_back("estimate is already planar: plane fit skipped");
  }

  const Trajectory& est = *evaluated;
  const double overlap_begin = std::max(est.t_begin(), std::max(gt.t_begin(), options.association.t_start));
  const double overlap_end = std::min(est.t_end(), std::min(gt.t_end(), options.association.t_end));
  if (overlap_end < overlap_begin) {
    std::ostringstream what;
    what.precision(16);
    what << "no time overlap: estimate " << est.t_begin() << ".." << est.t_end() << ", ground truth " << gt.t_begin()
         << ".." << gt.t_end();
    if (options.association.t_start > -1e299 || options.association.t_end < 1e299)
      what << ", window " << options.association.t_start << ".." << options.association.t_end;
    throw InputError(est.source + ": " + what.str());
  }

  r.association = Associate(est, gt, options.association);
  auto& matches = r.association.matches;
  if (matches.size() < 3)
    throw InputError(est.source + ": only " + std::to_string(matches.size()) +
                     " samples match the ground truth in time (at least 3 are needed)");

  std::vector<Eigen::Vector3d> model, data;
  model.reserve(matches.size());
  data.reserve(matches.size());
  r.errors.reserve(matches.size());
  for (const Match& m : matches) {
    model.push_back(m.est.position);
    data.push_back(m.gt.position);
  }
  AlignmentMode mode = options.align;
  // Constant estimated positions (a run that never moved, or failed) leave rotation and
  // scale undetermined: Umeyama returns R = I, c = 1 without a word. Say so; Sim(3) refuses.
  if (mode != AlignmentMode::kNone) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : model) mean += p;
    mean /= static_cast<double>(model.size());
    double spread2 = 0.0;
    for (const Eigen::Vector3d& p : model)
      spread2 +=
          (mode == AlignmentMode::kSe2 ? (p - mean).head<2>().squaredNorm() : (p - mean).squaredNorm());
    if (!(std::sqrt(spread2 / model.size()) > 1e-9)) {
      if (mode == AlignmentMode::kSim3)
        throw InputError(est.source +
                         ": the matched estimated positions are all equal: a Sim(3) alignment is "
                         "undefined (did the run fail?)");
      r.warnings.push_back(
          "alignment is degenerate: the matched estimated positions are all equal (did the run "
          "fail?); rotation set to identity");
    }
  }
  r.gt_from_est = AlignPoints(model, data, mode);

  const bool planar_compare = gt.planar;
  for (Match& m : matches) {
    m.est = Transform(r.gt_from_est, m.est, est.planar);
    const Eigen::Vector3d d = m.gt.position - m.est.position;
    r.errors.push_back(planar_compare ? d.head<2>().norm() : d.norm());
  }
  r.aligned_estimate.source = est.source;
  r.aligned_estimate.planar = est.planar;
  r.aligned_estimate.samples.reserve(est.size());
  for (const PoseSample& s : est.samples) r.aligned_estimate.samples.push_back(Transform(r.gt_from_est, s, est.planar));

  r.ate = ComputeStats(r.errors);
  r.histogram = ComputeHistogram(r.errors, options.histogram_bins);
  size_t stretch_begin = 0;
  for (size_t i = 1; i <= matches.size(); ++i) {
    if (i < matches.size() && matches[i].gt.t - matches[i - 1].gt.t <= options.length_max_gap_s) continue;
    std::vector<Eigen::Vector3d> gt_path;
    gt_path.reserve(i - stretch_begin);
    for (size_t k = stretch_begin; k < i; ++k) gt_path.push_back(matches[k].gt.position);
    r.length_gt += PathLength(gt_path);
    r.length_est += EstimateLengthBetween(r.aligned_estimate, matches[stretch_begin].gt.t, matches[i - 1].gt.t);
    ++r.length_stretches;
    stretch_begin = i;
  }

  if (relations) {
    if (est.planar) {
      r.relation_rpe = ComputeRelationRpe(r.aligned_estimate, *relations, options.association.t_start,
                                          options.association.t_end);
    } else {
      r.notes.push_back("relations RPE needs a planar estimate (use --plane-fit): not computed");
    }
  }
  if (est.planar == gt.planar) {
    r.kitti_rpe = ComputeKittiRpe(matches, options.rpe_lengths);
  } else {
    r.notes.push_back("per-distance RPE needs estimate and ground truth of the same kind (2-D or 3-D): not computed");
  }
  return r;
}

}  // namespace vismap
