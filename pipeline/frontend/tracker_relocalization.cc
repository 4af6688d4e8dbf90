// Tracker::TryRelocalize (tracker.h): a lost frame localized by the RelocalizationHook
// (relocalization_hook.h) and then tracked at that pose by the tracker's own two passes, so a
// relocalization counts only when the tracker's quality test accepts it at that pose; and
// Tracker::RelocalizedKeyframeBa, the local BA of the keyframe the relocalized frame becomes.
#include <algorithm>
#include <set>

#include "pipeline/core/log.h"
#include "pipeline/frontend/association.h"
#include "pipeline/frontend/map_builder.h"
#include "pipeline/frontend/tracker.h"

namespace vismap::frontend {

bool Tracker::TryRelocalize(const StereoFrame& frame, FrameResult* result,
                            std::vector<Association>* inliers) {
  const Stopwatch watch;
  const std::vector<Eigen::Vector2d> corners = CornerPixels(frame.corners[0]);
  if (static_cast<int>(corners.size()) < options_.quality.min_inliers_tracked) {
    result->note = "relocalization: too few corners (" + std::to_string(corners.size()) + ")";
    return false;
  }
  const cv::Mat descriptors = DescribeCorners(frame, 0, options_.map_points.surf_scale);
  const RelocalizationAnswer answer = relocalization_->Relocalize(map_, corners, descriptors);
  result->time.associate += watch.Seconds();
  if (!answer.localized) {
    result->note = "relocalization: " + answer.note;
    LogVerbose("frame " + std::to_string(frame.index) + ": " + result->note);
    return false;
  }
  TrackAround(answer.keyframe);

  FrameResult attempt;
  attempt.index = result->index;
  attempt.timestamp = result->timestamp;
  attempt.time = result->time;
  std::vector<Association> found;
  Track(frame, answer.world_from_left, &attempt, &found);
  const std::string against = "keyframe " + std::to_string(answer.keyframe.value) + " (frame " +
                              std::to_string(map_.keyframe(answer.keyframe).frame_index) + ", " +
                              std::to_string(answer.inliers) + " SURF inliers)";
  if (attempt.quality == TrackingQuality::kLost) {
    tracking_set_valid_ = false;
    result->time = attempt.time;
    result->note = "relocalized against " + against + " but tracking at that pose failed";
    LogVerbose("frame " + std::to_string(frame.index) + ": " + result->note);
    return false;
  }
  attempt.note =
      "relocalized against " + against + " after " + std::to_string(consecutive_lost_) + " lost frames";
  LogVerbose("frame " + std::to_string(frame.index) + ": " + attempt.note + ", " +
             std::to_string(attempt.inliers) + " tracking inliers");
  *result = std::move(attempt);
  *inliers = std::move(found);
  return true;
}

// Track against the map around the matched keyframe: the tracking set is the last keyframes'
// points plus those of the keyframes next to the match (ids within half the set's size), until a
// keyframe recomputes it (ProcessFrame sets it again after the relocalized frame's own keyframe,
// so it lasts until the next one). A match among the last keyframes changes nothing.
void Tracker::TrackAround(KeyframeId match) {
  relocalized_against_ = match;
  tracking_set_valid_ = false;
  const std::vector<MapPointId> usual = TrackingSet();
  std::set<MapPointId> around(usual.begin(), usual.end());
  const int64_t half = std::max(1, options_.tracking_set_keyframes / 2);
  for (const auto& [id, kf] : map_.keyframes()) {
    if (std::abs(id.value - match.value) > half) continue;
    for (MapPointId p : map_.PointsObservedBy(id)) {
      if (!map_.point(p).synthetic) around.insert(p);
    }
  }
  tracking_set_.assign(around.begin(), around.end());
  tracking_set_valid_ = true;
}

// The relocalized pose rests on points the map saw from far away (on tiny after 30 black frames:
// one wall 2 m ahead, mapped from 4-6 m with 7 cm depth scatter), so it is off by more than a
// tracked pose (10.7 cm and 3.1 deg of pitch there, the plane's rotation-translation ambiguity),
// and its re-observations of the old points sit at several pixels. The usual BA gate (Tukey, Eq.
// 3.26, k = 4.685 sigma, sigma (Eq. 3.27) from the whole window's residuals, 0.5 px floor: k = 2.3
// px) drops them as outliers and keeps the keyframe where tracking put it (10.7 -> 8.7 cm); with
// the gate's sigma floored at the frame's own tracking sigma they pull it back, and the 2 x 5
// iterations that suffice for a tracked keyframe stop short of convergence from that far
// (converged after 31 of 4 x 20; the keyframe then 6.3 cm off, the frames after the gap 0.040 m
// ATE against the un-gapped run's 0.033 m). docs/loops.md "Relocalization" has the measurements.
LocalBaOptions Tracker::RelocalizedKeyframeBa(LocalBaOptions usual, double tracking_sigma_px) {
  usual.min_sigma_px = std::max(usual.min_sigma_px, tracking_sigma_px);
  usual.robust_rounds = std::max(usual.robust_rounds, 4);
  usual.max_iterations = std::max(usual.max_iterations, 20);
  return usual;
}

}  // namespace vismap::frontend
