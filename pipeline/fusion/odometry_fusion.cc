#include "pipeline/fusion/odometry_fusion.h"

#include "pipeline/core/errors.h"
#include "pipeline/fusion/odometry_factors.h"
#include "pipeline/fusion/synthetic_points.h"

namespace vismap::fusion {

using frontend::KeyframeId;

OdometryFusion::OdometryFusion(FusionOptions options, OdometryTrack track)
    : options_(std::move(options)), track_(std::move(track)) {
  std::string error;
  VISMAP_CHECK(options_.Check(&error), error);
}

void OdometryFusion::Predict(double last_timestamp, const Rigid3d& last_world_from_left, double timestamp,
                             Rigid3d* predicted) {
  if (options_.prediction != "odometry") return;
  Rigid3d last_from_now;
  if (!track_.LeftFromLeft(last_timestamp, timestamp, &last_from_now)) return;
  *predicted = last_world_from_left * last_from_now;
  ++summary_.predictions_from_odometry;
}

bool OdometryFusion::Fallback(double last_timestamp, const Rigid3d& last_world_from_left, double timestamp,
                              int visual_inliers, Rigid3d* world_from_left) {
  if (visual_inliers >= options_.min_visual_inliers) return false;
  Rigid3d last_from_now;
  if (!track_.LeftFromLeft(last_timestamp, timestamp, &last_from_now)) return false;
  *world_from_left = last_world_from_left * last_from_now;
  ++summary_.frames_on_odometry;
  return true;
}

void OdometryFusion::OnKeyframe(KeyframeId keyframe, frontend::Map* map) {
  const double t = map->keyframe(keyframe).timestamp;
  const bool covered = track_.Covers(t);
  if (covered && have_last_keyframe_ && options_.odometry_factors && map->HasKeyframe(last_keyframe_)) {
    Rigid3d a_from_b;
    VISMAP_CHECK(track_.LeftFromLeft(last_keyframe_time_, t, &a_from_b), "odometry coverage");
    factors_.push_back(
        {last_keyframe_, keyframe, a_from_b,
         OdometrySqrtInformation(a_from_b, track_.robot_from_left(), options_.odometry_noise)});
    ++summary_.odometry_factors;
  }
  if (covered) {
    have_last_keyframe_ = true;
    last_keyframe_ = keyframe;
    last_keyframe_time_ = t;
  }

  int real_points = 0;
  for (frontend::MapPointId p : map->PointsObservedBy(keyframe)) real_points += !map->point(p).synthetic;
  if (real_points >= options_.weak_keyframe_points) return;
  weak_.push_back(keyframe);
  ++summary_.weak_keyframes;
  if (!options_.synthetic_points.enabled || !covered) return;
  // The other keyframes of the last n, where odometry says they are relative to this one.
  std::map<KeyframeId, Rigid3d> weak_from_keyframe;
  for (KeyframeId k : map->LastKeyframes(options_.synthetic_points.keyframes)) {
    Rigid3d weak_from_k;
    if (k != keyframe && track_.LeftFromLeft(t, map->keyframe(k).timestamp, &weak_from_k))
      weak_from_keyframe[k] = weak_from_k;
  }
  const SyntheticPointsSummary added =
      AddSyntheticPoints(keyframe, weak_from_keyframe, options_.synthetic_points, map);
  summary_.synthetic_points += added.points;
  summary_.synthetic_observations += added.observations;
}

void OdometryFusion::AddFactors(const frontend::Map& map, frontend::LocalBaConfig* config) {
  for (const frontend::RelativePoseFactor& f : factors_) {
    if (!map.HasKeyframe(f.a) || !map.HasKeyframe(f.b)) continue;
    if (config->free_keyframes.count(f.a) || config->free_keyframes.count(f.b))
      config->relative_pose_factors.push_back(f);
  }
}

}  // namespace vismap::fusion
