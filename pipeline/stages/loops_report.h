// What the `loops` stage writes about its queries (loops_stage.h): the candidates table, the
// nearest-neighbour matrix of thesis Fig. 5.7 as an image, and the comparison with ground truth.
#pragma once

#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pipeline/core/config.h"
#include "pipeline/frontend/map.h"
#include "pipeline/loop/loop_detector.h"
#include "pipeline/stages/loop_truth.h"

namespace vismap {

using KeyframeTruths = std::map<frontend::KeyframeId, KeyframeTruth>;

// One row per (query keyframe, candidate), best score first; a query without candidates has
// one row with empty candidate fields. Columns: query_keyframe, query_frame, rank,
// candidate_keyframe, candidate_frame, score, recent, matches, inliers, verified, kb_old_verified,
// kb_group_size, kb_group_spread_m, accepted, loop_match (this candidate is the accepted loop's
// match), true_revisit (1/0, empty without ground truth), verdict.
std::string CandidatesCsv(const frontend::Map& map, const std::vector<loop::LoopQueryResult>& results,
                          const KeyframeTruths& truth, double max_distance_m, double max_angle_deg);

// Fig. 5.7: x = query keyframe, y = candidate keyframe (both in creation order, y up), a dot
// per candidate: grey not verified, green verified recent, blue verified old, red the accepted
// loop's match. White background, a few pixels per keyframe (at most ~1000 px).
cv::Mat NeighbourMatrixImage(const frontend::Map& map, const std::vector<loop::LoopQueryResult>& results);

// Precision / recall of the candidates against ground truth (keys in loops_stage.h).
Json EvaluateCandidates(const frontend::Map& map, const std::vector<loop::LoopQueryResult>& results,
                        const KeyframeTruths& truth, const loop::LoopDetectorOptions& detector,
                        double max_distance_m, double max_angle_deg);

}  // namespace vismap
