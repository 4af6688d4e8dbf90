// Pose-graph initialization of full-loop BA (our addition to thesis §5.4.2; the idea of
// Strasdat et al., "Scale drift-aware large scale monocular SLAM", RSS 2010, §4, in SE(3)
// since a stereo rig has no scale drift): the keyframes' world_from_left poses are the
// vertices; consecutive keyframes are joined by the relative pose the tracked map gives them
// (odometry edges) and each accepted loop adds one edge match_from_query. Minimizing
//   sum_edges | W Log_SE3( measured_i_from_j^-1 * i_from_world * world_from_j ) |^2
// (W = diag(1/sigma_t I3, 1/sigma_r I3), the same for every edge unless a loop's is set apart)
// spreads the loop's error along the chain; the first keyframe is fixed (the gauge, §5.2).
// Every map point then moves rigidly with its source keyframe, so full-loop BA starts near
// its minimum and needs few iterations. Solved with Ceres (sparse normal Cholesky, one
// thread: deterministic).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "pipeline/core/geometry.h"
#include "pipeline/frontend/map.h"
#include "pipeline/loop/loop_types.h"

namespace vismap::loop {

struct PoseGraphOptions {
  double sigma_translation_m = 0.05;  // of an odometry edge, per keyframe step
  double sigma_rotation_rad = 0.01;
  // A loop edge's sigmas are these multiples of an odometry edge's (1 = as certain).
  double loop_sigma_factor = 1.0;
  int max_iterations = 100;
  bool Check(std::string* error) const;
};

struct PoseGraphEdge {
  frontend::KeyframeId from, to;  // the measurement is from_from_to (i_from_j)
  Rigid3d from_from_to;
  bool loop = false;
};

struct PoseGraphSummary {
  bool success = false;
  int vertices = 0, odometry_edges = 0, loop_edges = 0, iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double seconds = 0.0;
};

// Odometry edges between consecutive keyframes of `map` (by id) from their current poses,
// plus one edge per loop whose keyframes are in the map.
std::vector<PoseGraphEdge> BuildPoseGraph(const frontend::Map& map, const std::vector<AcceptedLoop>& loops);

// Optimizes `world_from_left` (keyframe -> pose, the first fixed) over the edges, in place.
PoseGraphSummary OptimizePoseGraph(const std::vector<PoseGraphEdge>& edges, const PoseGraphOptions& options,
                                   std::map<frontend::KeyframeId, Rigid3d>* world_from_left);

// The whole step on a map: build, optimize, set the keyframes' poses and move every point with
// its source keyframe (a point whose source keyframe is gone keeps its position).
PoseGraphSummary InitializeByPoseGraph(const std::vector<AcceptedLoop>& loops,
                                       const PoseGraphOptions& options, frontend::Map* map);

}  // namespace vismap::loop
