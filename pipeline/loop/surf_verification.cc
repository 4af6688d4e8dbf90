#include "pipeline/loop/surf_verification.h"

#include <cmath>
#include <limits>
#include <map>

#include "pipeline/core/errors.h"
#include "pipeline/features/descriptor_distance.h"

namespace vismap::loop {

bool VerificationOptions::Check(std::string* error) const {
  if (!(max_descriptor_distance > 0.0)) {
    *error = "max_descriptor_distance must be > 0";
  } else if (!(ratio > 0.0)) {
    *error = "ratio must be > 0";
  } else if (min_matches < 4 || min_inliers < 4) {
    *error = "min_matches and min_inliers must be >= 4 (P3P needs 4 points)";
  } else if (ransac.iterations < 1 || !(ransac.threshold_px > 0.0) || ransac.min_inliers < 4) {
    *error = "ransac: iterations >= 1, threshold_px > 0, min_inliers >= 4";
  } else {
    return refinement.Check(error);
  }
  return false;
}

VerificationOptions VerificationOptions::FromJson(JsonFields f) {
  VerificationOptions o;
  f.Read("max_descriptor_distance", &o.max_descriptor_distance);
  f.Read("ratio", &o.ratio);
  f.Read("min_matches", &o.min_matches);
  f.Read("min_inliers", &o.min_inliers);
  JsonFields r = f.Object("ransac");
  r.Read("iterations", &o.ransac.iterations);
  r.Read("threshold_px", &o.ransac.threshold_px);
  r.Read("min_inliers", &o.ransac.min_inliers);
  r.Finish();
  JsonFields p = f.Object("refinement");
  p.Read("max_iterations", &o.refinement.max_iterations);
  p.Read("tukey_c", &o.refinement.tukey_c);
  p.Read("min_sigma_px", &o.refinement.min_sigma_px);
  p.Read("max_final_sigma_px", &o.refinement.max_final_sigma_px);
  p.Finish();
  f.Finish();
  std::string error;
  if (!o.Check(&error)) f.Fail("verification", error);
  return o;
}

Json VerificationOptions::ToJson() const {
  return {{"max_descriptor_distance", max_descriptor_distance},
          {"ratio", ratio},
          {"min_matches", min_matches},
          {"min_inliers", min_inliers},
          {"ransac",
           {{"iterations", ransac.iterations},
            {"threshold_px", ransac.threshold_px},
            {"min_inliers", ransac.min_inliers}}},
          {"refinement",
           {{"max_iterations", refinement.max_iterations},
            {"tukey_c", refinement.tukey_c},
            {"min_sigma_px", refinement.min_sigma_px},
            {"max_final_sigma_px", refinement.max_final_sigma_px}}}};
}

QueryImage MakeQueryImage(const VocabularyTree& tree, std::vector<Eigen::Vector2d> keypoints,
                          std::vector<float> descriptors) {
  VISMAP_CHECK(descriptors.size() == keypoints.size() * static_cast<size_t>(tree.dims()),
               "descriptor rows do not match the keypoints");
  QueryImage q;
  q.words = tree.Transform(descriptors.data(), static_cast<int>(keypoints.size()));
  q.keypoints = std::move(keypoints);
  q.descriptors = std::move(descriptors);
  return q;
}

bool MakeQueryImageFromRows(const VocabularyTree& tree, const std::vector<Eigen::Vector2d>& keypoints,
                            const cv::Mat& rows, QueryImage* query) {
  if (rows.empty() || rows.rows != static_cast<int>(keypoints.size()) || rows.cols != tree.dims() ||
      rows.type() != CV_32F)
    return false;
  const cv::Mat dense = rows.isContinuous() ? rows : rows.clone();
  *query = MakeQueryImage(tree, keypoints,
                          std::vector<float>(dense.ptr<float>(0), dense.ptr<float>(0) + dense.total()));
  return true;
}

Verification VerifyAgainstKeyframe(const VocabularyTree& tree, const frontend::Map& map,
                                   frontend::KeyframeId candidate, const QueryImage& query,
                                   const VerificationOptions& options) {
  Verification out;
  const int dims = tree.dims();
  std::map<int, std::vector<int>> keypoints_by_node;  // the query's direct index
  for (size_t i = 0; i < query.words.direct_node.size(); ++i) {
    keypoints_by_node[query.words.direct_node[i]].push_back(static_cast<int>(i));
  }
  // keypoint -> (squared distance, point): the closest point claiming it.
  std::map<int, std::pair<float, frontend::MapPointId>> best_for_keypoint;
  const float max_d2 = static_cast<float>(options.max_descriptor_distance * options.max_descriptor_distance);
  const float ratio2 = static_cast<float>(options.ratio * options.ratio);
  for (frontend::MapPointId id : map.PointsObservedBy(candidate)) {
    const frontend::MapPoint& point = map.point(id);
    if (static_cast<int>(point.descriptor.size()) != dims) continue;
    int node = 0;
    tree.Quantize(point.descriptor.data(), &node);
    const auto bucket = keypoints_by_node.find(node);
    if (bucket == keypoints_by_node.end()) continue;
    float d1 = std::numeric_limits<float>::infinity(), d2 = d1;
    int best = -1;
    for (int k : bucket->second) {
      const float d = features::SquaredL2(point.descriptor.data(),
                                          &query.descriptors[static_cast<size_t>(k) * dims], dims);
      if (d < d1) {
        d2 = d1;
        d1 = d;
        best = k;
      } else if (d < d2) {
        d2 = d;
      }
    }
    if (best < 0 || d1 > max_d2 || (options.ratio < 1.0 && !(d1 < ratio2 * d2))) continue;
    const auto it = best_for_keypoint.find(best);
    if (it == best_for_keypoint.end() || d1 < it->second.first) best_for_keypoint[best] = {d1, id};
  }
  out.matches = static_cast<int>(best_for_keypoint.size());
  if (out.matches < options.min_matches) return out;

  std::vector<frontend::Correspondence2d3d> correspondences;
  std::vector<std::pair<int, frontend::MapPointId>> pairs;
  for (const auto& [keypoint, match] : best_for_keypoint) {
    correspondences.push_back({map.point(match.second).position_in_world, query.keypoints[keypoint]});
    pairs.emplace_back(keypoint, match.second);
  }
  const PinholeCamera& camera = map.rig().left;
  Rigid3d cam_from_world;
  std::vector<bool> ransac_inlier;
  if (!frontend::CoarsePoseRansac(camera, correspondences, options.ransac, &cam_from_world, &ransac_inlier))
    return out;
  std::vector<frontend::Correspondence2d3d> kept;
  for (size_t i = 0; i < correspondences.size(); ++i) {
    if (ransac_inlier[i]) kept.push_back(correspondences[i]);
  }
  const frontend::PoseRefinementSummary refined =
      frontend::RefinePose(camera, kept, options.refinement, &cam_from_world);
  if (!refined.success) return out;
  // Inliers of the refined pose among all matches, by the RANSAC threshold.
  for (size_t i = 0; i < correspondences.size(); ++i) {
    const Eigen::Vector3d in_cam = cam_from_world * correspondences[i].point_in_world;
    if (in_cam.z() <= 0.0) continue;
    if ((camera.Project(in_cam) - correspondences[i].pixel).norm() <= options.ransac.threshold_px) {
      out.inlier_matches.push_back(pairs[i]);
    }
  }
  out.inliers = static_cast<int>(out.inlier_matches.size());
  out.cam_from_world = cam_from_world;
  out.verified = out.inliers >= options.min_inliers;
  return out;
}

}  // namespace vismap::loop
