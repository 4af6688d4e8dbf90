#include "pipeline/stages/loops_report.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace vismap {

namespace {

// Keyframe id -> creation order (0, 1, ...).
std::map<frontend::KeyframeId, int> OrderOf(const frontend::Map& map) {
  std::map<frontend::KeyframeId, int> order;
  for (const auto& [id, kf] : map.keyframes()) order.emplace(id, static_cast<int>(order.size()));
  return order;
}

std::string Fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, v);
  return buffer;
}

// "" when unknown, else "1" / "0".
std::string TruthCell(const KeyframeTruths& truth, frontend::KeyframeId a, frontend::KeyframeId b, double d,
                      double angle) {
  const auto ia = truth.find(a), ib = truth.find(b);
  if (ia == truth.end() || ib == truth.end()) return "";
  return IsTrueRevisit(ia->second, ib->second, d, angle) ? "1" : "0";
}

double Ratio(int64_t num, int64_t den) { return den > 0 ? static_cast<double>(num) / den : 0.0; }

}  // namespace

std::string CandidatesCsv(const frontend::Map& map, const std::vector<loop::LoopQueryResult>& results,
                          const KeyframeTruths& truth, double max_distance_m, double max_angle_deg) {
  std::ostringstream csv;
  csv << "query_keyframe,query_frame,rank,candidate_keyframe,candidate_frame,score,recent,matches,inliers,"
         "verified,kb_old_verified,kb_group_size,kb_group_spread_m,accepted,loop_match,true_revisit,"
         "verdict\n";
  for (const loop::LoopQueryResult& r : results) {
    const std::string head =
        std::to_string(r.query.value) + "," + std::to_string(map.keyframe(r.query).frame_index);
    const std::string tail = std::to_string(r.old_verified) + "," + std::to_string(r.group_size) + "," +
                             Fixed(r.group_spread_m, 3) + "," + (r.accepted ? "1" : "0");
    if (r.candidates.empty()) {
      csv << head << ",,,,,,,,," << tail << ",,,\"" << r.verdict << "\"\n";
      continue;
    }
    for (size_t i = 0; i < r.candidates.size(); ++i) {
      const loop::LoopCandidate& c = r.candidates[i];
      csv << head << "," << i << "," << c.keyframe.value << "," << map.keyframe(c.keyframe).frame_index << ","
          << Fixed(c.score, 6) << "," << (c.recent ? 1 : 0) << "," << c.verification.matches << ","
          << c.verification.inliers << "," << (c.verification.verified ? 1 : 0) << "," << tail << ","
          << (r.accepted && r.loop.match == c.keyframe ? 1 : 0) << ","
          << TruthCell(truth, r.query, c.keyframe, max_distance_m, max_angle_deg) << ",\"" << r.verdict
          << "\"\n";
    }
  }
  return csv.str();
}

cv::Mat NeighbourMatrixImage(const frontend::Map& map, const std::vector<loop::LoopQueryResult>& results) {
  const std::map<frontend::KeyframeId, int> order = OrderOf(map);
  const int n = std::max<int>(1, static_cast<int>(order.size()));
  const int scale = std::max(1, std::min(8, 1000 / n));
  const int margin = 10;
  const int side = n * scale + 2 * margin;
  cv::Mat image(side, side, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(image, cv::Point(margin - 1, margin - 1), cv::Point(side - margin, side - margin),
                cv::Scalar(0, 0, 0));
  auto dot = [&](int x, int y, const cv::Scalar& colour) {
    const cv::Point top_left(margin + x * scale, margin + (n - 1 - y) * scale);
    cv::rectangle(image, cv::Rect(top_left.x, top_left.y, scale, scale), colour, cv::FILLED);
  };
  // Draw the accepted matches last so they stay visible (BGR colours).
  for (int pass = 0; pass < 2; ++pass) {
    for (const loop::LoopQueryResult& r : results) {
      const int x = order.at(r.query);
      for (const loop::LoopCandidate& c : r.candidates) {
        const bool match = r.accepted && r.loop.match == c.keyframe;
        if ((pass == 1) != match) continue;
        cv::Scalar colour(170, 170, 170);
        if (match) {
          colour = cv::Scalar(0, 0, 230);
        } else if (c.verification.verified) {
          colour = c.recent ? cv::Scalar(0, 160, 0) : cv::Scalar(220, 80, 0);
        }
        dot(x, order.at(c.keyframe), colour);
      }
    }
  }
  return image;
}

Json EvaluateCandidates(const frontend::Map& map, const std::vector<loop::LoopQueryResult>& results,
                        const KeyframeTruths& truth, const loop::LoopDetectorOptions& detector,
                        double max_distance_m, double max_angle_deg) {
  const std::map<frontend::KeyframeId, int> order = OrderOf(map);
  int64_t old_candidates = 0, old_candidates_true = 0, old_verified = 0, old_verified_true = 0;
  int64_t revisit_queries = 0, revisit_found = 0, true_accepted = 0, false_accepted = 0;
  for (const loop::LoopQueryResult& r : results) {
    const auto q = truth.find(r.query);
    if (q == truth.end()) continue;
    // Is there any old keyframe (already in the database, not recent) at the same place?
    bool revisit = false;
    for (const auto& [id, t] : truth) {
      if (order.at(r.query) - order.at(id) >= detector.recent_keyframes &&
          IsTrueRevisit(q->second, t, max_distance_m, max_angle_deg)) {
        revisit = true;
        break;
      }
    }
    bool found = false;
    for (const loop::LoopCandidate& c : r.candidates) {
      const auto t = truth.find(c.keyframe);
      if (c.recent || t == truth.end()) continue;
      const bool is_true = IsTrueRevisit(q->second, t->second, max_distance_m, max_angle_deg);
      ++old_candidates;
      old_candidates_true += is_true;
      if (c.verification.verified) {
        ++old_verified;
        old_verified_true += is_true;
        found |= is_true;
      }
    }
    revisit_queries += revisit;
    revisit_found += revisit && found;
    if (r.accepted && truth.count(r.loop.match)) {
      const bool ok = IsTrueRevisit(q->second, truth.at(r.loop.match), max_distance_m, max_angle_deg);
      true_accepted += ok;
      false_accepted += !ok;
    }
  }
  Json j;
  j["thresholds"] = {{"max_distance_m", max_distance_m}, {"max_angle_deg", max_angle_deg}};
  j["keyframes_with_truth"] = static_cast<int64_t>(truth.size());
  j["old_candidates"] = old_candidates;
  j["old_candidates_true"] = old_candidates_true;
  j["tree_precision"] = Ratio(old_candidates_true, old_candidates);  // before verification
  j["old_verified"] = old_verified;
  j["old_verified_true"] = old_verified_true;
  j["precision"] = Ratio(old_verified_true, old_verified);  // of the verified old candidates
  j["revisit_queries"] = revisit_queries;                   // queries with a true old keyframe
  j["revisit_queries_found"] = revisit_found;               // ... and a verified true old candidate
  j["recall"] = Ratio(revisit_found, revisit_queries);
  j["true_accepted"] = true_accepted;
  j["false_accepted"] = false_accepted;
  return j;
}

}  // namespace vismap
