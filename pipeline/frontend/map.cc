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

Map::Map(const Map& other)
    : rig_(other.rig_),
      keyframes_(other.keyframes_),
      points_(other.points_),
      points_by_keyframe_(other.points_by_keyframe_),
      next_keyframe_(other.next_keyframe_),
      next_point_(other.next_point_),
      num_observations_(other.num_observations_) {
  RebuildIndex();
}

Map& Map::operator=(const Map& other) {
  if (this == &other) return *this;
  Map copy(other);
  *this = std::move(copy);
  return *this;
}

void Map::RebuildIndex() {
  keyframe_index_.assign(static_cast<size_t>(next_keyframe_), nullptr);
  point_index_.assign(static_cast<size_t>(next_point_), nullptr);
  for (auto& [id, kf] : keyframes_) keyframe_index_[static_cast<size_t>(id.value)] = &kf;
  for (auto& [id, p] : points_) point_index_[static_cast<size_t>(id.value)] = &p;
}

KeyframeId Map::AddKeyframe(Keyframe keyframe) {
  const KeyframeId id(next_keyframe_++);
  keyframe.id = id;
  Keyframe& stored = keyframes_.emplace(id, std::move(keyframe)).first->second;
  keyframe_index_.resize(static_cast<size_t>(next_keyframe_), nullptr);
  keyframe_index_[static_cast<size_t>(id.value)] = &stored;
  points_by_keyframe_[id];
  return id;
}

MapPointId Map::AddPoint(MapPoint point) {
  const MapPointId id(next_point_++);
  std::vector<Observation> observations = std::move(point.observations);
  point.observations.clear();
  point.id = id;
  MapPoint& stored = points_.emplace(id, std::move(point)).first->second;
  point_index_.resize(static_cast<size_t>(next_point_), nullptr);
  point_index_[static_cast<size_t>(id.value)] = &stored;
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
  Observation stored = observation;
  const PinholeCamera& camera = rig_.camera(observation.camera);
  stored.ideal_pixel = camera.NormalizedToPixelIdeal(camera.PixelToNormalized(observation.pixel));
  p.observations.insert(at, stored);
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
  point_index_[static_cast<size_t>(point_id.value)] = nullptr;
  points_.erase(point_id);
}

void Map::RemoveKeyframe(KeyframeId id) {
  VISMAP_CHECK(PointsObservedBy(id).empty(), "keyframe " << id.value << " still has observations");
  keyframe_index_[static_cast<size_t>(id.value)] = nullptr;
  keyframes_.erase(id);
  points_by_keyframe_.erase(id);
}

const Keyframe& Map::keyframe(KeyframeId id) const {
  const Keyframe* kf = Find(keyframe_index_, id);
  VISMAP_CHECK(kf != nullptr, "unknown keyframe " << id.value);
  return *kf;
}

Keyframe& Map::mutable_keyframe(KeyframeId id) {
  Keyframe* kf = Find(keyframe_index_, id);
  VISMAP_CHECK(kf != nullptr, "unknown keyframe " << id.value);
  return *kf;
}

const MapPoint& Map::point(MapPointId id) const {
  const MapPoint* p = Find(point_index_, id);
  VISMAP_CHECK(p != nullptr, "unknown map point " << id.value);
  return *p;
}

MapPoint& Map::mutable_point(MapPointId id) {
  MapPoint* p = Find(point_index_, id);
  VISMAP_CHECK(p != nullptr, "unknown map point " << id.value);
  return *p;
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
