// SURF verification of a vocabulary-tree candidate (thesis §4.3 and §5.4.1: "outlier keyframes
// are removed by comparing each keyframe to the current frame using SURF features"): the
// query image's descriptors are matched against the map points the candidate keyframe
// observes, comparing only descriptors under the same node of the tree's direct index, then a
// robust pose of the query camera against those points: P3P-RANSAC
// (pipeline/frontend/coarse_pose.h) refined by the Tukey reweighting of Eq. 4.10
// (pipeline/frontend/pose_refinement.h).
//
//   QueryImage q = MakeQueryImage(tree, keypoints, descriptors);   // left keypoints + SURF rows
//   Verification v = VerifyAgainstKeyframe(tree, map, candidate, q, options);
//   if (v.verified) { v.cam_from_world ... v.inlier_matches ... }
// Matching: for every candidate point (in id order) its nearest query descriptor under the
// same node, kept when below max_descriptor_distance and Lowe's ratio to the second nearest;
// a query keypoint claimed by several points keeps the closest. Deterministic.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/core/config.h"
#include "pipeline/core/geometry.h"
#include "pipeline/frontend/coarse_pose.h"
#include "pipeline/frontend/map.h"
#include "pipeline/frontend/pose_refinement.h"
#include "pipeline/loop/vocabulary_tree.h"

namespace vismap::loop {

struct VerificationOptions {
  double max_descriptor_distance = 0.4;  // Euclidean, unit SURF rows
  double ratio = 0.8;                    // Lowe's ratio (>= 1 disables)
  int min_matches = 25;                  // fewer descriptor matches: not verified, no RANSAC
  int min_inliers = 20;                  // inliers of the refined pose needed to verify
  frontend::CoarsePoseOptions ransac{500, 3.0, 12};
  frontend::PoseRefinementOptions refinement;

  bool Check(std::string* error) const;
  static VerificationOptions FromJson(JsonFields fields);
  Json ToJson() const;
};

// A query image as the verification sees it: distorted pixels of the left camera, descriptor
// rows (tree.dims() floats each) and their words / direct index.
struct QueryImage {
  std::vector<Eigen::Vector2d> keypoints;
  std::vector<float> descriptors;
  ImageWords words;
};
QueryImage MakeQueryImage(const VocabularyTree& tree, std::vector<Eigen::Vector2d> keypoints,
                          std::vector<float> descriptors);
// The same from a frame's corners and their SURF rows (CV_32F, one per corner); false (and
// *query untouched) when the rows do not fit the tree (none, another count, size or type).
bool MakeQueryImageFromRows(const VocabularyTree& tree, const std::vector<Eigen::Vector2d>& keypoints,
                            const cv::Mat& rows, QueryImage* query);

struct Verification {
  bool verified = false;
  int matches = 0;         // descriptor matches
  int inliers = 0;         // of the refined pose (0 when RANSAC failed)
  Rigid3d cam_from_world;  // the query's left camera in the map's world (when inliers > 0)
  // (query keypoint, map point) of the inliers, by keypoint index.
  std::vector<std::pair<int, frontend::MapPointId>> inlier_matches;
};

Verification VerifyAgainstKeyframe(const VocabularyTree& tree, const frontend::Map& map,
                                   frontend::KeyframeId candidate, const QueryImage& query,
                                   const VerificationOptions& options);

}  // namespace vismap::loop
