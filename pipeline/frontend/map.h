// The map of the thesis (§4.1, Eq. 4.1-4.4): keyframes, each a stereo pair whose right pose
// follows from the left one through the fixed stereo extrinsic, and map points with a 3-D
// position, a SURF descriptor, a patch and their observations (keyframe, camera, pixel).
// Ordered containers and typed ids throughout, so iteration order (and hence every result)
// is deterministic.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "pipeline/core/camera.h"
#include "pipeline/core/geometry.h"

namespace vismap::frontend {

// A strongly typed integer id: a KeyframeId cannot be passed where a MapPointId is expected.
template <typename Tag>
struct TypedId {
  int64_t value = -1;
  constexpr TypedId() = default;
  constexpr explicit TypedId(int64_t v) : value(v) {}
  bool valid() const { return value >= 0; }
  friend bool operator<(TypedId a, TypedId b) { return a.value < b.value; }
  friend bool operator==(TypedId a, TypedId b) { return a.value == b.value; }
  friend bool operator!=(TypedId a, TypedId b) { return a.value != b.value; }
};
using KeyframeId = TypedId<struct KeyframeTag>;
using MapPointId = TypedId<struct MapPointTag>;

enum class CameraSide : uint8_t { kLeft = 0, kRight = 1 };
const char* CameraSideName(CameraSide side);

// The calibrated stereo rig. Pixels handed to the map are measured (distorted) pixels of
// these cameras; right_from_left is never optimized.
struct StereoRig {
  PinholeCamera left;
  PinholeCamera right;
  Rigid3d right_from_left;
  const PinholeCamera& camera(CameraSide side) const { return side == CameraSide::kLeft ? left : right; }
  double baseline() const { return right_from_left.translation.norm(); }
};

struct Observation {
  KeyframeId keyframe;
  CameraSide camera = CameraSide::kLeft;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // measured pixel in that camera's image
  // `pixel` undistorted onto that camera's ideal pinhole (what bundle adjustment compares with
  // projections): set by Map::AddObservation, once, since undistorting is iterative (camera.cc).
  Eigen::Vector2d ideal_pixel = Eigen::Vector2d::Zero();
};

// Keypoints and descriptors of one image of a keyframe (descriptor rows, `descriptor_size`
// floats each; empty when the variant uses patches only).
struct ImageFeatures {
  std::vector<Eigen::Vector2d> keypoints;
  std::vector<float> descriptors;
  int descriptor_size = 0;
};

struct Keyframe {
  KeyframeId id;
  int frame_index = -1;  // index of the dataset frame it was made from
  double timestamp = 0.0;
  Rigid3d world_from_left;
  ImageFeatures features[2];  // [kLeft], [kRight]
};

struct MapPoint {
  MapPointId id;
  Eigen::Vector3d position_in_world = Eigen::Vector3d::Zero();
  std::vector<float> descriptor;  // SURF descriptor of the source keypoint (may be empty)
  std::vector<uint8_t> patch;     // the 8x8 patch around the source keypoint (may be empty)
  KeyframeId source_keyframe;
  std::vector<Observation> observations;  // sorted by (keyframe, camera)
  // A synthetic map point (§5.5): placed at random in front of a weak keyframe, observed where
  // odometry says it appears; never tracked or re-observed, only bundle-adjusted.
  bool synthetic = false;
};

class Map {
 public:
  explicit Map(StereoRig rig);
  // Copies rebuild the id index (it points into the containers); moves keep it (std::map's
  // nodes move with the container).
  Map(const Map& other);
  Map& operator=(const Map& other);
  Map(Map&&) = default;
  Map& operator=(Map&&) = default;

  const StereoRig& rig() const { return rig_; }

  // Assigns the next id and stores the keyframe; returns the id.
  KeyframeId AddKeyframe(Keyframe keyframe);
  // Assigns the next id and stores the point with its observations (each must name an
  // existing keyframe, at most one per keyframe and camera).
  MapPointId AddPoint(MapPoint point);
  // Adds an observation; false if that (keyframe, camera) already observes the point.
  bool AddObservation(MapPointId point, const Observation& observation);
  // Removes the observation of `point` in (keyframe, camera); false if there was none.
  bool RemoveObservation(MapPointId point, KeyframeId keyframe, CameraSide camera);
  void RemovePoint(MapPointId point);
  // Removes a keyframe that no map point observes (VISMAP_CHECK otherwise).
  void RemoveKeyframe(KeyframeId keyframe);

  bool HasKeyframe(KeyframeId id) const { return Find(keyframe_index_, id) != nullptr; }
  bool HasPoint(MapPointId id) const { return Find(point_index_, id) != nullptr; }
  const Keyframe& keyframe(KeyframeId id) const;
  Keyframe& mutable_keyframe(KeyframeId id);
  const MapPoint& point(MapPointId id) const;
  MapPoint& mutable_point(MapPointId id);
  const std::map<KeyframeId, Keyframe>& keyframes() const { return keyframes_; }
  const std::map<MapPointId, MapPoint>& points() const { return points_; }

  // Points observed (in either camera) by a keyframe, in id order.
  const std::set<MapPointId>& PointsObservedBy(KeyframeId keyframe) const;
  // The last n keyframes by id (oldest first).
  std::vector<KeyframeId> LastKeyframes(int n) const;

  Rigid3d WorldFromCamera(KeyframeId keyframe, CameraSide camera) const;
  Rigid3d CameraFromWorld(KeyframeId keyframe, CameraSide camera) const;

  int64_t num_observations() const { return num_observations_; }

 private:
  StereoRig rig_;
  std::map<KeyframeId, Keyframe> keyframes_;
  std::map<MapPointId, MapPoint> points_;
  std::map<KeyframeId, std::set<MapPointId>> points_by_keyframe_;
  // id.value -> its element in keyframes_ / points_ (null once removed): O(1) lookups on the
  // tracker's hot path, where std::map::find was 4.5 % of a bicocca run (issue 12). The
  // containers stay the order of iteration.
  std::vector<Keyframe*> keyframe_index_;
  std::vector<MapPoint*> point_index_;
  template <typename T, typename Id>
  static T* Find(const std::vector<T*>& index, Id id) {
    return id.value >= 0 && id.value < static_cast<int64_t>(index.size()) ? index[static_cast<size_t>(id.value)]
                                                                          : nullptr;
  }
  void RebuildIndex();
  int64_t next_keyframe_ = 0;
  int64_t next_point_ = 0;
  int64_t num_observations_ = 0;
};

}  // namespace vismap::frontend
