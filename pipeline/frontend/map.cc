#include "pipeline/frontend/map.h"

#include <algorithm>

#include "pipeline/core/errors.h"

namespace vismap::frontend {

const char* CameraSideName(CameraSide side) { return side == CameraSide::kLeft ? "left" : "right"; }

namespace {

bool ObservationLess(const Observation& a, const Observation& b) {
  if (a.keyframe != b.keyframe) return a.keyframe < b.keyframe;
  return a.camera < b.camera;
}

}  // namespace

Map::Map(StereoRig rig) : rig_(std::move(rig)) {}

KeyframeId Map::AddKeyframe(Keyframe keyframe) {
  const KeyframeId id(next_keyframe_++);
  keyframe.id = id;
  keyframes_.emplace(id, std::move(keyframe));
  points_by_keyframe_[id];
  return id;
}

MapPointId Map::AddPoint(MapPoint point) {
  const MapPointId id(next_point_++);
  std::vector<Observation> observations = std::move(point.observations);
  point.observations.clear();
  point.id = id;
  points_.emplace(id, std::move(point));
  for (const Observation& o : observations) {
    VISMAP_CHECK(AddObservation(id, o), "duplicate observation of a new map point in keyframe "
                                            << o.keyframe.value << " " << CameraSideName(o.camera));
  }
  return id;
}

bool Map::AddObservation(MapPointId point_id, const Observation& observation) {
  VISMAP_CHECK(HasKeyframe(observation.keyframe),
               "observation names unknown keyframe " << observation.keyframe.value);
  MapPoint& p = mutable_point(point_id);
  auto at = std::lower_bound(p.observations.begin(), p.observations.end(), observation, ObservationLess);
  if (at != p.observations.end() && at->keyframe == observation.keyframe &&
      at->camera == observation.camera) {
    return false;
  }
  p.observations.insert(at, observation);
  points_by_keyframe_[observation.keyframe].insert(point_id);
  ++num_observations_;
  return true;
}

bool Map::RemoveObservation(MapPointId point_id, KeyframeId keyframe, CameraSide camera) {
  MapPoint& p = mutable_point(point_id);
  auto at = std::find_if(p.observations.begin(), p.observations.end(),
                         [&](const Observation& o) { return o.keyframe == keyframe && o.camera == camera; });
  if (at == p.observations.end()) return false;
  p.observations.erase(at);
  --num_observations_;
  const bool still_seen = std::any_of(p.observations.begin(), p.observations.end(),
                                      [&](const Observation& o) { return o.keyframe == keyframe; });
  if (!still_seen) points_by_keyframe_[keyframe].erase(point_id);
  return true;
}

void Map::RemovePoint(MapPointId point_id) {
  const MapPoint& p = point(point_id);
  for (const Observation& o : p.observations) points_by_keyframe_[o.keyframe].erase(point_id);
  num_observations_ -= static_cast<int64_t>(p.observations.size());
  points_.erase(point_id);
}

void Map::RemoveKeyframe(KeyframeId id) {
  VISMAP_CHECK(PointsObservedBy(id).empty(), "keyframe " << id.value << " still has observations");
  keyframes_.erase(id);
  points_by_keyframe_.erase(id);
}

const Keyframe& Map::keyframe(KeyframeId id) const {
  auto it = keyframes_.find(id);
  VISMAP_CHECK(it != keyframes_.end(), "unknown keyframe " << id.value);
  return it->second;
}

Keyframe& Map::mutable_keyframe(KeyframeId id) {
  auto it = keyframes_.find(id);
  VISMAP_CHECK(it != keyframes_.end(), "unknown keyframe " << id.value);
  return it->second;
}

const MapPoint& Map::point(MapPointId id) const {
  auto it = points_.find(id);
  VISMAP_CHECK(it != points_.end(), "unknown map point " << id.value);
  return it->second;
}

MapPoint& Map::mutable_point(MapPointId id) {
  auto it = points_.find(id);
  VISMAP_CHECK(it != points_.end(), "unknown map point " << id.value);
  return it->second;
}

const std::set<MapPointId>& Map::PointsObservedBy(KeyframeId keyframe) const {
  auto it = points_by_keyframe_.find(keyframe);
  VISMAP_CHECK(it != points_by_keyframe_.end(), "unknown keyframe " << keyframe.value);
  return it->second;
}

std::vector<KeyframeId> Map::LastKeyframes(int n) const {
  std::vector<KeyframeId> ids;
  for (auto it = keyframes_.rbegin(); it != keyframes_.rend() && static_cast<int>(ids.size()) < n; ++it) {
    ids.push_back(it->first);
  }
  std::reverse(ids.begin(), ids.end());
  return ids;
}

Rigid3d Map::WorldFromCamera(KeyframeId id, CameraSide camera) const {
  const Rigid3d& world_from_left = keyframe(id).world_from_left;
  if (camera == CameraSide::kLeft) return world_from_left;
  return world_from_left * rig_.right_from_left.Inverse();
}

Rigid3d Map::CameraFromWorld(KeyframeId id, CameraSide camera) const {
  return WorldFromCamera(id, camera).Inverse();
}

}  // namespace vismap::frontend
