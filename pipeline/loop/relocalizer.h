// Relocalization / global localization (thesis §4.3, Fig. 4.2, the "wake-up" problem): a single
// image with no pose prior is localized against a map by querying the vocabulary tree for the
// most similar keyframes, SURF-verifying each against its map points (surf_verification.h:
// direct-index matching, P3P-RANSAC, Tukey refinement) and taking the candidate with the most
// inliers.
//
//   QueryImage q = MakeQueryImage(tree, corner_pixels, surf_rows);      // the lost frame's left image
//   Relocalization r = Relocalize(tree, database, map, q, RelocalizerOptions());
//   if (r.localized) resume tracking at r.world_from_left (same gauge as the map)
// `database` holds the map's keyframes (e.g. LoopDetector::database() online, or
// BuildKeyframeDatabase offline). Deterministic.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "pipeline/core/geometry.h"
#include "pipeline/frontend/map.h"
#include "pipeline/loop/keyframe_database.h"
#include "pipeline/loop/surf_verification.h"

namespace vismap::loop {

struct RelocalizerOptions {
  int candidates = 5;  // keyframes verified, best score first
  VerificationOptions verification;
};

struct Relocalization {
  bool localized = false;
  frontend::KeyframeId keyframe;  // the verified keyframe with the most inliers
  double score = 0.0;
  int matches = 0;
  int inliers = 0;
  Rigid3d world_from_left;
  // (query keypoint, map point) of the pose inliers against `keyframe`, by keypoint index.
  std::vector<std::pair<int, frontend::MapPointId>> inlier_matches;
  std::string note;  // why not localized
};

Relocalization Relocalize(const VocabularyTree& tree, const KeyframeDatabase& database,
                          const frontend::Map& map, const QueryImage& query,
                          const RelocalizerOptions& options);

// A tree trained on the left descriptors of every keyframe of `map` that has them (the
// "train on the run's own keyframes" case); VISMAP_CHECK: at least one keyframe has them.
VocabularyTree TrainOnKeyframes(const frontend::Map& map, const VocabularyOptions& options);

// Every keyframe of `map` with left descriptors, inserted under its id.
void BuildKeyframeDatabase(const VocabularyTree& tree, const frontend::Map& map, KeyframeDatabase* database);

}  // namespace vismap::loop
