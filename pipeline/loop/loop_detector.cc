#include "pipeline/loop/loop_detector.h"

#include <algorithm>
#include <exception>
#include <sstream>

#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/parallel_slices.h"

namespace vismap::loop {

bool LoopDetectorOptions::Check(std::string* error) const {
  if (neighbours < 1) {
    *error = "neighbours must be >= 1";
  } else if (skip_latest < 0 || recent_keyframes < 0) {
    *error = "skip_latest and recent_keyframes must be >= 0";
  } else if (min_old_frames < 1) {
    *error = "min_old_frames must be >= 1";
  } else if (max_group_gap < 1) {
    *error = "max_group_gap must be >= 1";
  } else if (!(max_group_spread_m > 0.0)) {
    *error = "max_group_spread_m must be > 0";
  } else if (min_loop_separation < 0) {
    *error = "min_loop_separation must be >= 0";
  } else if (recent_frames < 0 || !(min_loop_separation_m >= 0.0)) {
    *error = "recent_frames and min_loop_separation_m must be >= 0";
  } else {
    return verification.Check(error);
  }
  return false;
}

LoopDetectorOptions LoopDetectorOptions::FromJson(JsonFields f) {
  LoopDetectorOptions o;
  f.Read("neighbours", &o.neighbours);
  f.Read("skip_latest", &o.skip_latest);
  f.Read("recent_keyframes", &o.recent_keyframes);
  f.Read("min_score", &o.min_score);
  o.verification = VerificationOptions::FromJson(f.Object("verification"));
  f.Read("min_old_frames", &o.min_old_frames);
  f.Read("max_group_gap", &o.max_group_gap);
  f.Read("max_group_spread_m", &o.max_group_spread_m);
  f.Read("min_loop_separation", &o.min_loop_separation);
  f.Read("recent_frames", &o.recent_frames);
  f.Read("min_loop_separation_m", &o.min_loop_separation_m);
  f.Finish();
  std::string error;
  if (!o.Check(&error)) f.Fail("", error);
  return o;
}

Json LoopDetectorOptions::ToJson() const {
  return {{"neighbours", neighbours},
          {"skip_latest", skip_latest},
          {"recent_keyframes", recent_keyframes},
          {"min_score", min_score},
          {"verification", verification.ToJson()},
          {"min_old_frames", min_old_frames},
          {"max_group_gap", max_group_gap},
          {"max_group_spread_m", max_group_spread_m},
          {"min_loop_separation", min_loop_separation},
          {"recent_frames", recent_frames},
          {"min_loop_separation_m", min_loop_separation_m}};
}

LoopDetector::LoopDetector(const VocabularyTree* tree, LoopDetectorOptions options)
    : tree_(tree), options_(std::move(options)), database_(tree) {
  std::string error;
  VISMAP_CHECK(options_.Check(&error), error);
}

namespace {

// The keyframe's left image as a query (no words when its descriptors do not fit the tree).
QueryImage KeyframeQuery(const VocabularyTree& tree, const frontend::Map& map, frontend::KeyframeId keyframe) {
  const frontend::ImageFeatures& left =
      map.keyframe(keyframe).features[static_cast<int>(frontend::CameraSide::kLeft)];
  std::vector<float> descriptors;
  if (left.descriptor_size == tree.dims()) descriptors = left.descriptors;
  std::vector<Eigen::Vector2d> keypoints =
      descriptors.empty() ? std::vector<Eigen::Vector2d>() : left.keypoints;
  return MakeQueryImage(tree, std::move(keypoints), std::move(descriptors));
}

}  // namespace

void LoopDetector::Insert(const frontend::Map& map, frontend::KeyframeId keyframe) {
  database_.Add(keyframe.value, KeyframeQuery(*tree_, map, keyframe).words);
  order_of_[keyframe.value] = inserted_;
  ++inserted_;
}

void LoopDetector::Retrain(const VocabularyTree* tree, const frontend::Map& map) {
  tree_ = tree;
  database_ = KeyframeDatabase(tree);
  std::vector<std::pair<int64_t, int64_t>> by_order;  // (order, id)
  for (const auto& [id, order] : order_of_) by_order.emplace_back(order, id);
  std::sort(by_order.begin(), by_order.end());
  for (const auto& [order, id] : by_order)
    database_.Add(id, KeyframeQuery(*tree_, map, frontend::KeyframeId(id)).words);
}

LoopQueryResult LoopDetector::Evaluate(const frontend::Map& map, const QueryImage& query, int frame_index,
                                       const Eigen::Vector3d& centre) const {
  LoopQueryResult result;
  const int64_t order = inserted_;
  const int64_t newest_admitted = order - 1 - options_.skip_latest;
  const std::vector<DatabaseHit> hits = database_.Query(
      query.words, options_.neighbours, [&](int64_t id) { return order_of_.at(id) <= newest_admitted; });
  std::vector<char> verify;
  for (const DatabaseHit& hit : hits) {
    LoopCandidate c;
    c.keyframe = frontend::KeyframeId(hit.id);
    c.score = hit.score;
    c.recent = order - order_of_.at(hit.id) < options_.recent_keyframes;
    if (c.recent && options_.recent_frames > 0 && map.HasKeyframe(c.keyframe))
      c.recent = frame_index - map.keyframe(c.keyframe).frame_index < options_.recent_frames;
    verify.push_back(hit.score >= options_.min_score && map.HasKeyframe(c.keyframe));
    result.candidates.push_back(std::move(c));
  }
  // The verifications (SURF matching and P3P-RANSAC, most of a query's time) are independent:
  // each candidate's on a thread, into its slot; the first failure in candidate order rethrown.
  std::vector<std::exception_ptr> failure(result.candidates.size());
  ForSlices(result.candidates.size(), threads_, 1, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      if (!verify[k]) continue;
      try {
        result.candidates[k].verification =
            VerifyAgainstKeyframe(*tree_, map, result.candidates[k].keyframe, query, options_.verification);
      } catch (...) {
        failure[k] = std::current_exception();
      }
    }
  });
  for (const std::exception_ptr& f : failure) {
    if (f) std::rethrow_exception(f);
  }
  ApplyHeuristics(map, centre, &result);
  return result;
}

LoopQueryResult LoopDetector::Probe(const frontend::Map& map, const QueryImage& query, int frame_index,
                                    const Rigid3d& world_from_left) const {
  const Stopwatch watch;
  LoopQueryResult result = Evaluate(map, query, frame_index, world_from_left.translation);
  result.seconds = watch.Seconds();
  return result;
}

LoopQueryResult LoopDetector::AddKeyframe(const frontend::Map& map, frontend::KeyframeId keyframe) {
  const Stopwatch watch;
  const QueryImage query = KeyframeQuery(*tree_, map, keyframe);
  const int frame_index = map.keyframe(keyframe).frame_index;
  LoopQueryResult result = Evaluate(map, query, frame_index, map.keyframe(keyframe).world_from_left.translation);
  result.query = keyframe;
  const int64_t order = inserted_;
  if (result.accepted) {
    result.loop.query = keyframe;
    accepted_.push_back(result.loop);
    last_loop_order_ = order;
    last_loop_query_ = keyframe;
  }
  database_.Add(keyframe.value, query.words);
  order_of_[keyframe.value] = order;
  ++inserted_;
  result.seconds = watch.Seconds();
  return result;
}

void LoopDetector::ApplyHeuristics(const frontend::Map& map, const Eigen::Vector3d& query_centre,
                                   LoopQueryResult* result) const {
  std::vector<const LoopCandidate*> old;
  for (const LoopCandidate& c : result->candidates) {
    if (!c.recent && c.verification.verified) old.push_back(&c);
  }
  result->old_verified = static_cast<int>(old.size());
  if (old.empty()) {
    result->verdict = "no verified old keyframe";
    return;
  }
  // Groups of consecutive ids (Fig. 5.7: the second line parallel to the diagonal).
  std::sort(old.begin(), old.end(),
            [](const LoopCandidate* a, const LoopCandidate* b) { return a->keyframe < b->keyframe; });
  std::vector<std::vector<const LoopCandidate*>> groups;
  for (const LoopCandidate* c : old) {
    if (groups.empty() || c->keyframe.value - groups.back().back()->keyframe.value > options_.max_group_gap) {
      groups.emplace_back();
    }
    groups.back().push_back(c);
  }
  auto inliers_of = [](const std::vector<const LoopCandidate*>& g) {
    int n = 0;
    for (const LoopCandidate* c : g) n += c->verification.inliers;
    return n;
  };
  const std::vector<const LoopCandidate*>* best_group = &groups.front();
  for (const auto& g : groups) {
    if (g.size() > best_group->size() ||
        (g.size() == best_group->size() && inliers_of(g) > inliers_of(*best_group))) {
      best_group = &g;
    }
  }
  const LoopCandidate* best = best_group->front();
  for (const LoopCandidate* c : *best_group) {
    if (c->verification.inliers > best->verification.inliers) best = c;
  }
  const Eigen::Vector3d centre = map.keyframe(best->keyframe).world_from_left.translation;
  double spread = 0.0;
  for (const LoopCandidate* c : *best_group) {
    spread = std::max(spread, (map.keyframe(c->keyframe).world_from_left.translation - centre).norm());
  }
  result->group_size = static_cast<int>(best_group->size());
  result->group_spread_m = spread;
  std::ostringstream why;
  if (result->group_size < options_.min_old_frames) {
    why << "K_B group of " << result->group_size << " < " << options_.min_old_frames;
  } else if (spread > options_.max_group_spread_m) {
    why << "K_B group spread " << spread << " m > " << options_.max_group_spread_m;
  } else if (last_loop_order_ >= 0 && inserted_ - last_loop_order_ < options_.min_loop_separation &&
             (options_.min_loop_separation_m == 0.0 || !map.HasKeyframe(last_loop_query_) ||
              (map.keyframe(last_loop_query_).world_from_left.translation - query_centre).norm() <
                  options_.min_loop_separation_m)) {
    why << "within " << options_.min_loop_separation << " keyframes";
    if (options_.min_loop_separation_m > 0.0) why << " and " << options_.min_loop_separation_m << " m";
    why << " of the last loop";
  } else {
    result->accepted = true;
    why << "accepted";
    AcceptedLoop& loop = result->loop;
    loop.match = best->keyframe;
    loop.score = best->score;
    loop.surf_matches = best->verification.matches;
    loop.inliers = best->verification.inliers;
    // match_from_query = match_from_world * world_from_query (loop_types.h).
    loop.match_from_query = map.CameraFromWorld(best->keyframe, frontend::CameraSide::kLeft) *
                            best->verification.cam_from_world.Inverse();
    loop.inlier_matches = best->verification.inlier_matches;
  }
  result->verdict = why.str();
}

}  // namespace vismap::loop
