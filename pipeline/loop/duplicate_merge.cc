#include "pipeline/loop/duplicate_merge.h"

#include <algorithm>
#include <map>
#include <vector>

#include "pipeline/features/descriptor_distance.h"

namespace vismap::loop {

using frontend::CameraSide;
using frontend::KeyframeId;
using frontend::Map;
using frontend::MapPoint;
using frontend::MapPointId;
using frontend::Observation;

bool DuplicateMergeOptions::Check(std::string* error) const {
  if (end_keyframes < 1 || start_keyframes < 0) {
    *error = "merge: end_keyframes >= 1 and start_keyframes >= 0";
    return false;
  }
  if (!(max_descriptor_distance > 0.0) || !(ratio > 0.0 && ratio <= 1.0) || !(max_distance_m > 0.0)) {
    *error = "merge: max_descriptor_distance > 0, 0 < ratio <= 1, max_distance_m > 0";
    return false;
  }
  return refinement.Check(error);
}

namespace {

std::vector<KeyframeId> Ordered(const Map& map) {
  std::vector<KeyframeId> ids;
  ids.reserve(map.keyframes().size());
  for (const auto& [id, kf] : map.keyframes()) ids.push_back(id);
  return ids;
}

bool ShareAView(const MapPoint& a, const MapPoint& b) {
  for (const Observation& oa : a.observations) {
    for (const Observation& ob : b.observations) {
      if (oa.keyframe == ob.keyframe && oa.camera == ob.camera) return true;
    }
  }
  return false;
}

// Copies every observation of `from` into `into` and deletes `from` (thesis §5.4.2); false,
// leaving both, when they share a (keyframe, camera).
bool Merge(MapPointId from, MapPointId into, Map* map) {
  if (from == into || !map->HasPoint(from) || !map->HasPoint(into)) return false;
  if (ShareAView(map->point(from), map->point(into))) return false;
  const std::vector<Observation> observations = map->point(from).observations;
  map->RemovePoint(from);
  for (const Observation& o : observations) map->AddObservation(into, o);
  return true;
}

bool ObservedByAny(const MapPoint& p, const std::set<KeyframeId>& keyframes) {
  for (const Observation& o : p.observations) {
    if (keyframes.count(o.keyframe)) return true;
  }
  return false;
}

// The point of `keyframe` observed in its left image at `pixel` (within 0.5 px), if any.
MapPointId PointAtLeftPixel(const Map& map, KeyframeId keyframe, const Eigen::Vector2d& pixel) {
  for (MapPointId id : map.PointsObservedBy(keyframe)) {
    for (const Observation& o : map.point(id).observations) {
      if (o.keyframe == keyframe && o.camera == CameraSide::kLeft && (o.pixel - pixel).norm() < 0.5)
        return id;
    }
  }
  return MapPointId();
}

// A keyframe's left camera localized against start-side points (Fig. 5.9 c): P3P-RANSAC then
// the Tukey refinement; `k_px` is the refinement's cut-off.
struct Localized {
  bool ok = false;
  Rigid3d left_from_world;
  double k_px = 0.0;
};

Localized Localize(const Map& map, const std::vector<frontend::Correspondence2d3d>& left,
                   const DuplicateMergeOptions& options) {
  Localized l;
  std::vector<bool> inlier;
  if (!frontend::CoarsePoseRansac(map.rig().left, left, options.ransac, &l.left_from_world, &inlier))
    return l;
  const frontend::PoseRefinementSummary refined =
      frontend::RefinePose(map.rig().left, left, options.refinement, &l.left_from_world);
  l.ok = refined.success;
  l.k_px = refined.tukey_k_px;
  return l;
}

// Whether `point_in_world` reprojects within k of the observation at the localized pose.
bool Agrees(const Map& map, const Localized& at, const Eigen::Vector3d& point_in_world,
            const Observation& o) {
  Eigen::Vector3d in_cam = at.left_from_world * point_in_world;
  if (o.camera == CameraSide::kRight) in_cam = map.rig().right_from_left * in_cam;
  return in_cam.z() > 1e-6 && (map.rig().camera(o.camera).Project(in_cam) - o.pixel).norm() <= at.k_px;
}

// The nearest and second nearest descriptor distance seen so far, and the nearest's index.
struct Best {
  double d1 = 1e300, d2 = 1e300;
  int index = -1;
};

void Offer(Best* b, double d, int index) {
  if (d < b->d1) {
    b->d2 = b->d1;
    b->d1 = d;
    b->index = index;
  } else if (d < b->d2) {
    b->d2 = d;
  }
}

}  // namespace

std::set<KeyframeId> EndWindow(const Map& map, KeyframeId query, int n) {
  const std::vector<KeyframeId> ids = Ordered(map);
  const auto at = std::find(ids.begin(), ids.end(), query);
  std::set<KeyframeId> window;
  if (at == ids.end()) return window;
  for (auto it = at; window.size() < static_cast<size_t>(n); --it) {
    window.insert(*it);
    if (it == ids.begin()) break;
  }
  return window;
}

std::set<KeyframeId> StartWindow(const Map& map, KeyframeId match, int n) {
  const std::vector<KeyframeId> ids = Ordered(map);
  const auto at = std::find(ids.begin(), ids.end(), match);
  std::set<KeyframeId> window;
  if (at == ids.end()) return window;
  const int pos = static_cast<int>(at - ids.begin());
  for (int i = std::max(0, pos - n); i <= std::min<int>(static_cast<int>(ids.size()) - 1, pos + n); ++i)
    window.insert(ids[i]);
  return window;
}

DuplicateMergeSummary MergeLoopDuplicates(const AcceptedLoop& loop, const DuplicateMergeOptions& options,
                                          Map* map) {
  DuplicateMergeSummary summary;
  if (!map->HasKeyframe(loop.query) || !map->HasKeyframe(loop.match)) return summary;
  const std::set<KeyframeId> end = EndWindow(*map, loop.query, options.end_keyframes);
  std::set<KeyframeId> start = StartWindow(*map, loop.match, options.start_keyframes);
  for (KeyframeId id : end) start.erase(id);
  if (start.empty()) return summary;

  // M_f: seen at the start; M_l: created at the end and not seen at the start.
  std::vector<MapPointId> start_points, end_points;
  for (KeyframeId id : start) {
    for (MapPointId p : map->PointsObservedBy(id)) start_points.push_back(p);
  }
  std::sort(start_points.begin(), start_points.end());
  start_points.erase(std::unique(start_points.begin(), start_points.end()), start_points.end());
  for (const auto& [id, p] : map->points()) {
    if (end.count(p.source_keyframe) && !p.descriptor.empty() && !ObservedByAny(p, start))
      end_points.push_back(id);
  }
  summary.candidates = static_cast<int>(end_points.size());
  const Rigid3d start_from_end = map->keyframe(loop.match).world_from_left * loop.match_from_query *
                                 map->keyframe(loop.query).world_from_left.Inverse();

  // Candidate pairs (end point, start point), each point in at most one.
  std::vector<std::pair<MapPointId, MapPointId>> pairs;
  std::set<MapPointId> paired;
  auto propose = [&](MapPointId from, MapPointId into) {
    if (paired.count(from) || paired.count(into)) return;
    if (ShareAView(map->point(from), map->point(into))) {
      ++summary.rejected_shared_view;
      return;
    }
    pairs.emplace_back(from, into);
    paired.insert(from);
    paired.insert(into);
  };

  // The loop's own verified matches first (query keypoint -> start point), gated the same way.
  const frontend::ImageFeatures& query_left = map->keyframe(loop.query).features[0];
  for (const auto& [keypoint, start_point] : loop.inlier_matches) {
    if (keypoint < 0 || keypoint >= static_cast<int>(query_left.keypoints.size()) ||
        !map->HasPoint(start_point))
      continue;
    const MapPointId end_point = PointAtLeftPixel(*map, loop.query, query_left.keypoints[keypoint]);
    if (!end_point.valid() || ObservedByAny(map->point(end_point), start)) continue;
    const double gap =
        (start_from_end * map->point(end_point).position_in_world - map->point(start_point).position_in_world)
            .norm();
    if (gap <= options.max_distance_m) propose(end_point, start_point);
  }

  // Descriptor matching under the geometric gate, mutual nearest neighbours with the ratio test.
  const double max_d2 = options.max_descriptor_distance * options.max_descriptor_distance;
  std::vector<Best> best_of_end(end_points.size()), best_of_start(start_points.size());
  for (size_t i = 0; i < end_points.size(); ++i) {
    if (!map->HasPoint(end_points[i])) continue;
    const MapPoint& l = map->point(end_points[i]);
    const Eigen::Vector3d carried = start_from_end * l.position_in_world;
    for (size_t j = 0; j < start_points.size(); ++j) {
      if (!map->HasPoint(start_points[j])) continue;
      const MapPoint& f = map->point(start_points[j]);
      if (f.descriptor.size() != l.descriptor.size()) continue;
      if ((f.position_in_world - carried).squaredNorm() > options.max_distance_m * options.max_distance_m)
        continue;
      const double d = features::SquaredL2(l.descriptor.data(), f.descriptor.data(),
                                           static_cast<int>(l.descriptor.size()));
      Offer(&best_of_end[i], d, static_cast<int>(j));
      Offer(&best_of_start[j], d, static_cast<int>(i));
    }
  }
  const double ratio2 = options.ratio * options.ratio;
  for (size_t i = 0; i < end_points.size(); ++i) {
    const Best& a = best_of_end[i];
    if (a.index < 0 || a.d1 > max_d2 || a.d1 > ratio2 * a.d2) continue;
    if (best_of_start[a.index].index != static_cast<int>(i)) continue;
    propose(end_points[i], start_points[a.index]);
  }

  // Localize each end keyframe against the start side: the points it already shares with the
  // start and the start copies of its candidates. A candidate is merged when its end copy's
  // observations agree with the start copy's position in at least one localized end keyframe
  // and disagree in none; a shared point's observation that disagrees is removed (Fig. 5.9 c).
  std::set<MapPointId> start_side(start_points.begin(), start_points.end());
  std::map<MapPointId, MapPointId> start_of;  // end copy -> start copy
  for (const auto& [from, into] : pairs) start_of[from] = into;
  std::map<MapPointId, int> good, bad;
  std::set<MapPointId> touched;
  for (KeyframeId id : end) {
    std::vector<frontend::Correspondence2d3d> left;
    std::vector<std::pair<MapPointId, Observation>> checks;  // (point whose position is tested, observation)
    for (MapPointId p : map->PointsObservedBy(id)) {
      const auto pair = start_of.find(p);
      const MapPointId tested = pair != start_of.end() ? pair->second : p;
      if (pair == start_of.end() && !start_side.count(p)) continue;
      for (const Observation& o : map->point(p).observations) {
        if (o.keyframe != id) continue;
        checks.emplace_back(p, o);
        if (o.camera == CameraSide::kLeft) left.push_back({map->point(tested).position_in_world, o.pixel});
      }
    }
    if (left.empty()) continue;
    const Localized at = Localize(*map, left, options);
    if (!at.ok) continue;
    ++summary.localized_keyframes;
    for (const auto& [p, o] : checks) {
      const auto pair = start_of.find(p);
      const bool agrees =
          Agrees(*map, at, map->point(pair != start_of.end() ? pair->second : p).position_in_world, o);
      if (pair != start_of.end()) {
        ++(agrees ? good : bad)[p];
      } else if (!agrees) {
        summary.outliers_removed += map->RemoveObservation(p, id, o.camera);
        touched.insert(p);
      }
    }
  }
  for (const auto& [from, into] : pairs) {
    if (good[from] > 0 && bad[from] == 0) {
      summary.merged += Merge(from, into, map);
    } else {
      ++summary.rejected_by_localization;
    }
  }
  for (MapPointId p : touched) {
    if (map->HasPoint(p) && map->point(p).observations.size() < 2) {
      map->RemovePoint(p);
      ++summary.points_removed;
    }
  }
  return summary;
}

}  // namespace vismap::loop
