// Loop correction, first steps (thesis §5.4.2, Fig. 5.9 a-c): merge the duplicate map points
// of a closed loop, then localize the loop's end keyframes robustly against the loop's start
// and drop their outlier measurements.
//
// Duplicates: a place seen at the loop's start and again at its end holds two map points per
// world point, because the end keyframes' drifted poses did not let the tracker recognize the
// old points (Fig. 5.9 a). The SURF descriptors of the points created in the last i keyframes
// up to the loop's query ("M_l") are compared with those of the points seen by the keyframes
// around the loop's match ("M_f", the loop's start); a pair is merged when
//   - the descriptors are mutual nearest neighbours, closer than max_descriptor_distance and
//     passing the ratio test (as the tracker's SURF association, tracker_options.h), and
//   - M_l, carried to the start side by the loop's relative pose
//     (world_from_match * match_from_query * query_from_world), lies within max_distance_m of
//     M_f (our geometric gate: descriptor matches alone accept repeated texture), and
//   - the two points are never observed in the same (keyframe, camera): then they are two
//     different image features, not one.
// The robust pose's inlier matches of the accepted loop (query keypoint -> start point) are
// candidates first, under the same gate.
//
// Localization (Fig. 5.9 b-c): each end keyframe is localized in its left image against the
// start side, i.e. the start points it already observes and the start copies of its
// candidates (P3P-RANSAC, coarse_pose.h, then the Tukey refinement, pose_refinement.h). A
// candidate is merged only when its end copy's observations reproject within the
// refinement's cut-off k in at least one localized end keyframe and beyond it in none (on the
// tiny preset, merging on descriptors and the gate alone took wrong pairs that moved
// least-squares BA's mean ATE from 0.055 to 0.135 m); an already shared point's observation
// beyond k is removed, since full-loop BA is plain least squares (Fig. 5.9 e). The keyframes'
// poses are left unchanged (Fig. 5.9 d): the pose graph (pose_graph.h) moves them.
// Merging copies every observation of M_l into M_f and deletes M_l (the thesis's rule), so
// the merged point has exactly the observations of both.
#pragma once

#include <set>
#include <string>

#include "pipeline/frontend/coarse_pose.h"
#include "pipeline/frontend/map.h"
#include "pipeline/frontend/pose_refinement.h"
#include "pipeline/loop/loop_types.h"

namespace vismap::loop {

struct DuplicateMergeOptions {
  int end_keyframes = 10;                 // i: keyframes up to and including the query whose points are M_l
  int start_keyframes = 10;               // keyframes on each side of the match whose points are M_f
  double max_descriptor_distance = 0.35;  // L2 of unit-length SURF descriptors
  double ratio = 0.8;                     // best / second best distance
  double max_distance_m = 0.5;            // geometric gate after the loop's relative pose
  frontend::CoarsePoseOptions ransac;
  frontend::PoseRefinementOptions refinement;
  bool Check(std::string* error) const;
};

struct DuplicateMergeSummary {
  int candidates = 0;                // M_l points with a descriptor
  int merged = 0;                    // points deleted into their duplicate
  int rejected_shared_view = 0;      // pairs observed in one (keyframe, camera)
  int rejected_by_localization = 0;  // pairs the end keyframes' localization did not confirm
  int localized_keyframes = 0;       // end keyframes localized against the start
  int outliers_removed = 0;          // observations removed by that localization
  int points_removed = 0;            // points left with fewer than two observations
};

// The end window (the last `end_keyframes` keyframes up to `loop.query`) and the start window
// (`start_keyframes` on each side of `loop.match`), by map order.
std::set<frontend::KeyframeId> EndWindow(const frontend::Map& map, frontend::KeyframeId query, int n);
std::set<frontend::KeyframeId> StartWindow(const frontend::Map& map, frontend::KeyframeId match, int n);

// Merges duplicates of one loop and localizes its end keyframes (see above). InputError-free:
// a loop whose keyframes are not in the map is skipped (summary all zero).
DuplicateMergeSummary MergeLoopDuplicates(const AcceptedLoop& loop, const DuplicateMergeOptions& options,
                                          frontend::Map* map);

}  // namespace vismap::loop
