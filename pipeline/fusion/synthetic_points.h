// Synthetic map points (thesis §5.5, §6.5): a keyframe with few real map points (a white wall,
// a dark corridor) would have nothing linking it to the rest of the map, so neither local nor
// full-loop BA could hold it. We place up to `max_points` random 3-D points in front of it and
// store where each appears in this keyframe and in the previous ones, through their poses
// relative to it as the odometry measured them:
//   world_from_left_k (odometry) = world_from_left_weak * left_weak_from_left_k (odometry)
// so the stored pixels are exact projections through those odometry-shifted poses, and the
// BA that sees them pulls the keyframes towards the odometry's relative poses (§5.5: "P_{1,O}
// ... reprojected ... stored as a measurement of M_s in P_{1,C}").
//
// Each point is drawn uniformly in the weak keyframe's left image (ideal pixels, a border of
// 5 % kept free) at a depth uniform in [min_depth_m, max_depth_m], and kept only when it also
// lands in the image of at least one other keyframe (§5.5: "the reprojected position lies
// within the last two keyframes"); it is observed in both cameras of every keyframe whose
// image it lands in. Draws come from std::mt19937_64(seed + weak keyframe id): deterministic.
#pragma once

#include <map>

#include "pipeline/frontend/map.h"
#include "pipeline/fusion/fusion_options.h"

namespace vismap::fusion {

struct SyntheticPointsSummary {
  int points = 0;
  int observations = 0;
  int draws = 0;  // candidates drawn (points that landed in no other keyframe were dropped)
};

// `weak_from_keyframe`: for each other keyframe, left_weak_from_left_k from odometry (the weak
// keyframe itself is implied). Adds the points to `map` with `synthetic` set.
SyntheticPointsSummary AddSyntheticPoints(frontend::KeyframeId weak,
                                          const std::map<frontend::KeyframeId, Rigid3d>& weak_from_keyframe,
                                          const SyntheticPointOptions& options, frontend::Map* map);

}  // namespace vismap::fusion
