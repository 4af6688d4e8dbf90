#include "evaluation/association.h"

#include "pipeline/core/errors.h"

namespace vismap {

// Index i with samples[i].t <= t <= samples[i+1].t (advancing from *hint).
static size_t Bracket(const std::vector<PoseSample>& s, double t, size_t* hint) {
  size_t i = *hint < s.size() ? *hint : 0;
  if (s[i].t > t) i = 0;
  while (i + 2 < s.size() && s[i + 1].t < t) ++i;
  *hint = i;
  return i;
}

PoseSample InterpolatePose(const Trajectory& traj, double t, size_t* hint) {
  const auto& s = traj.samples;
  VISMAP_CHECK(!s.empty() && t >= s.front().t && t <= s.back().t, "time outside the trajectory");
  if (s.size() == 1) return s[0];
  const size_t i = Bracket(s, t, hint);
  const PoseSample& a = s[i];
  const PoseSample& b = s[i + 1];
  const double u = (t - a.t) / (b.t - a.t);
  PoseSample out;
  out.t = t;
  out.position = (1.0 - u) * a.position + u * b.position;
  if (traj.planar) {
    out.heading = (1.0 - u) * a.heading + u * b.heading;
    out.rotation = HeadingRotation(out.heading);
  } else {
    out.rotation = a.rotation.slerp(u, b.rotation);
    out.heading = (1.0 - u) * a.heading + u * b.heading;
  }
  return out;
}

Association Associate(const Trajectory& est, const Trajectory& gt, const AssociationOptions& options) {
  Association result;
  if (est.empty() || gt.empty()) return result;
  size_t hint = 0;
  result.matches.reserve(gt.size());
  for (const PoseSample& g : gt.samples) {
    if (g.t < options.t_start || g.t > options.t_end) continue;
    ++result.gt_in_window;
    if (g.t < est.t_begin() || g.t > est.t_end()) {
      ++result.outside_span;
      continue;
    }
    if (options.max_gap > 0.0 && est.size() > 1) {
      const size_t i = Bracket(est.samples, g.t, &hint);
      const PoseSample& a = est.samples[i];
      const PoseSample& b = est.samples[i + 1];
      // A time that coincides with an estimate sample is never "in a gap".
      if (b.t - a.t > options.max_gap && g.t != a.t && g.t != b.t) {
        ++result.skipped_by_gap;
        continue;
      }
    }
    result.matches.push_back({g, InterpolatePose(est, g.t, &hint)});
  }
  return result;
}

}  // namespace vismap
