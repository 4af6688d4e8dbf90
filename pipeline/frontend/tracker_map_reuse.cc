// Map reuse after a loop (thesis §6.8: "If we detect a loop, we use the map points created in
// the 20 nearest keyframes instead of the 20 last created keyframes for local localization"):
// Tracker::OfferToLoopClosing asks the LoopClosingHook (loop_closing_hook.h) at each new
// keyframe; once it closes a loop, Tracker::UpdateReuseKeyframes picks, every frame, the
// keyframes nearest to the predicted pose, so a revisited place is tracked on its old points,
// the new keyframes re-observe them and the map builder creates points only where no old one
// was matched (Tracker::AddKeyframe's `occupied` pixels). A lap driven again that way makes
// almost no keyframes, so Tracker::RevisitQuery asks the hook about plain tracked frames too,
// every revisit_query_distance_m, and makes a frame that closes a loop a keyframe (the loop
// becomes an edge between keyframes, for the pose graph and the ba stage).
#include <algorithm>
#include <cmath>
#include <tuple>

#include "pipeline/core/log.h"
#include "pipeline/frontend/tracker.h"

namespace vismap::frontend {

namespace {

Eigen::Vector3d ViewingDirection(const Rigid3d& world_from_left) {
  return world_from_left.rotation * Eigen::Vector3d::UnitZ();
}

// The n keyframes nearest to the camera among those looking within max_angle_deg of it,
// nearest first (ties by id).
std::vector<KeyframeId> NearestViewingKeyframes(const Map& map, const Rigid3d& world_from_left,
                                                double max_angle_deg, int n) {
  const Eigen::Vector3d centre = world_from_left.translation;
  const Eigen::Vector3d direction = ViewingDirection(world_from_left);
  const double min_cos = std::cos(max_angle_deg * M_PI / 180.0);
  std::vector<std::tuple<double, KeyframeId>> near;  // (distance, id)
  for (const auto& [id, kf] : map.keyframes()) {
    if (ViewingDirection(kf.world_from_left).dot(direction) < min_cos) continue;
    near.emplace_back((kf.world_from_left.translation - centre).norm(), id);
  }
  const size_t count = std::min<size_t>(near.size(), static_cast<size_t>(std::max(0, n)));
  std::partial_sort(near.begin(), near.begin() + count, near.end());
  std::vector<KeyframeId> chosen;
  for (size_t i = 0; i < count; ++i) chosen.push_back(std::get<1>(near[i]));
  return chosen;
}

}  // namespace

std::vector<KeyframeId> Tracker::TrackingKeyframes() const {
  if (map_reuse_) return reuse_keyframes_;
  return map_.LastKeyframes(options_.tracking_set_keyframes);
}

KeyframeId Tracker::ReferenceKeyframe(const Rigid3d& world_from_left) const {
  if (map_reuse_) {
    const std::vector<KeyframeId> nearest =
        NearestViewingKeyframes(map_, world_from_left, reuse_options_.max_angle_deg, 1);
    if (!nearest.empty()) return nearest.front();
  }
  const std::vector<KeyframeId> last = map_.LastKeyframes(1);
  return last.empty() ? KeyframeId() : last.front();
}

void Tracker::UpdateReuseKeyframes(const Rigid3d& world_from_left) {
  std::vector<KeyframeId> chosen = NearestViewingKeyframes(map_, world_from_left, reuse_options_.max_angle_deg,
                                                           options_.tracking_set_keyframes);
  std::sort(chosen.begin(), chosen.end());
  // No keyframe looks this way (a turn into unmapped space): the last keyframes, as before a loop.
  if (chosen.empty()) chosen = map_.LastKeyframes(options_.tracking_set_keyframes);
  if (chosen == reuse_keyframes_) return;
  reuse_keyframes_ = std::move(chosen);
  tracking_set_valid_ = false;
}

void Tracker::OfferToLoopClosing(KeyframeId id, bool reinitialized, FrameResult* result) {
  if (!loop_closing_) return;
  if (reinitialized) map_reuse_ = false;  // the nearest keyframes may lie in another gauge
  const LoopClosure closure = loop_closing_->OnKeyframe(id, &map_);
  if (!closure.closed) return;
  ++loops_closed_;
  if (!map_reuse_) {
    map_reuse_ = true;
    reuse_keyframes_.clear();
  }
  UpdateReuseKeyframes(map_.keyframe(id).world_from_left);
  tracking_set_valid_ = false;
  char moved[32];
  std::snprintf(moved, sizeof(moved), "%.3f", closure.correction_m);
  const std::string note = "loop closed against keyframe " + std::to_string(closure.match.value) + " (frame " +
                           std::to_string(map_.keyframe(closure.match).frame_index) + ", " +
                           std::to_string(closure.inliers) + " inliers; keyframe moved " + moved + " m)";
  result->note = result->note.empty() ? note : result->note + "; " + note;
  LogVerbose("keyframe " + std::to_string(id.value) + ": " + note);
}

bool Tracker::RevisitQueryDue(const Rigid3d& world_from_left) const {
  return map_reuse_ && loop_closing_ && reuse_options_.revisit_query_distance_m > 0.0 &&
         (world_from_left.translation - revisit_origin_).norm() >= reuse_options_.revisit_query_distance_m;
}

void Tracker::RevisitQuery(const StereoFrame& frame, const std::vector<Association>& inliers,
                           FrameResult* result) {
  revisit_origin_ = result->world_from_left.translation;
  const RevisitAnswer answer = loop_closing_->RevisitQuery(
      map_, frame.index, result->world_from_left, CornerPixels(frame.corners[0]),
      DescribeCorners(frame, 0, options_.map_points.surf_scale));
  if (!answer.loop) return;
  ++revisit_keyframes_;
  result->note = "revisit query: a loop against keyframe " + std::to_string(answer.match.value) + " (" +
                 std::to_string(answer.inliers) + " inliers), made a keyframe";
  AddKeyframe(frame, inliers, result, /*make_points=*/false);
}

}  // namespace vismap::frontend
