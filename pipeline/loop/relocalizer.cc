#include "pipeline/loop/relocalizer.h"

#include "pipeline/core/errors.h"

namespace vismap::loop {

Relocalization Relocalize(const VocabularyTree& tree, const KeyframeDatabase& database,
                          const frontend::Map& map, const QueryImage& query,
                          const RelocalizerOptions& options) {
  Relocalization out;
  if (query.keypoints.empty()) {
    out.note = "the image has no features";
    return out;
  }
  const std::vector<DatabaseHit> hits = database.Query(query.words, options.candidates);
  if (hits.empty()) {
    out.note = "no keyframe shares a word with the image";
    return out;
  }
  int best_inliers = 0;
  for (const DatabaseHit& hit : hits) {
    const frontend::KeyframeId id(hit.id);
    if (!map.HasKeyframe(id)) continue;
    const Verification v = VerifyAgainstKeyframe(tree, map, id, query, options.verification);
    if (v.matches > out.matches && !out.localized) out.matches = v.matches;
    if (!v.verified || v.inliers <= best_inliers) continue;
    best_inliers = v.inliers;
    out.localized = true;
    out.keyframe = id;
    out.score = hit.score;
    out.matches = v.matches;
    out.inliers = v.inliers;
    out.world_from_left = v.cam_from_world.Inverse();
    out.inlier_matches = v.inlier_matches;
  }
  if (!out.localized) {
    out.note = "none of the " + std::to_string(hits.size()) + " most similar keyframes verified (best " +
               std::to_string(out.matches) + " descriptor matches)";
  }
  return out;
}

VocabularyTree TrainOnKeyframes(const frontend::Map& map, const VocabularyOptions& options) {
  std::vector<TrainingDocument> documents;
  int dims = 0;
  for (const auto& [id, kf] : map.keyframes()) {
    const frontend::ImageFeatures& left = kf.features[0];
    if (left.descriptor_size <= 0 || left.descriptors.empty()) continue;
    dims = left.descriptor_size;
    documents.push_back({left.descriptors});
  }
  VISMAP_CHECK(!documents.empty(), "no keyframe carries SURF descriptors");
  return VocabularyTree::Train(documents, dims, options);
}

void BuildKeyframeDatabase(const VocabularyTree& tree, const frontend::Map& map, KeyframeDatabase* database) {
  for (const auto& [id, kf] : map.keyframes()) {
    const frontend::ImageFeatures& left = kf.features[0];
    if (left.descriptor_size != tree.dims() || left.descriptors.empty()) continue;
    database->Add(id.value, tree.Transform(left.descriptors.data(), static_cast<int>(left.keypoints.size())));
  }
}

}  // namespace vismap::loop
