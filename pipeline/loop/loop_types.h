// What the `loops` stage hands to the `ba` stage (DESIGN.md stages 4-5): the accepted loops,
// each a newer keyframe localized against an older one of K_B (thesis §5.4.1, Fig. 5.7), and
// the file RUN/loop_candidates/loops.json that carries them. Both stages and the online
// loop-closing tracker use these types; nothing here depends on how loops are found.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "pipeline/core/geometry.h"
#include "pipeline/frontend/map.h"

namespace vismap::loop {

struct AcceptedLoop {
  frontend::KeyframeId query;  // the newer keyframe, where the loop was detected (the loop's end)
  frontend::KeyframeId match;  // the older keyframe it was localized against (the loop's start)
  double score = 0.0;          // vocabulary-tree similarity of the pair (L1 score, higher = closer)
  int surf_matches = 0;        // SURF matches between the query and the match side's map points
  int inliers = 0;             // inliers of the robust pose
  // The query's left camera in the match's left camera, from the robust pose of the query
  // against the match side's map points: match_from_query = match_from_world * world_from_query.
  Rigid3d match_from_query;
  // The robust pose's inliers: (index of a left keypoint of the query keyframe, map point of
  // the match side it was matched to). The `ba` stage uses them to merge duplicates.
  std::vector<std::pair<int, frontend::MapPointId>> inlier_matches;
};

// RUN/loop_candidates/loops.json: {"format_version": 1, "loops": [{"query": .., "match": ..,
// "score": .., "surf_matches": .., "inliers": .., "match_from_query": [tx, ty, tz, qx, qy, qz,
// qw], "inlier_matches": [[keypoint, point], ...]}, ...]}, in the order the loops were accepted.
constexpr int kLoopsFileVersion = 1;
void WriteLoopsFile(const std::string& path, const std::vector<AcceptedLoop>& loops);
// InputError naming the file (and the loop's index) on a missing file, a wrong version or a
// malformed entry.
std::vector<AcceptedLoop> ReadLoopsFile(const std::string& path);

}  // namespace vismap::loop
