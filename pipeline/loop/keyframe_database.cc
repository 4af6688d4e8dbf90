#include "pipeline/loop/keyframe_database.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "pipeline/core/errors.h"

namespace vismap::loop {

void KeyframeDatabase::Add(int64_t id, const ImageWords& words) {
  VISMAP_CHECK(!entries_.count(id), "database entry " << id << " added twice");
  if (inverted_.size() < static_cast<size_t>(tree_->num_words())) inverted_.resize(tree_->num_words());
  for (const auto& [word, weight] : words.bow) inverted_[word].push_back({id, weight});
  entries_.emplace(id, words);
}

const ImageWords& KeyframeDatabase::words(int64_t id) const {
  const auto it = entries_.find(id);
  VISMAP_CHECK(it != entries_.end(), "no database entry " << id);
  return it->second;
}

std::vector<DatabaseHit> KeyframeDatabase::Query(const ImageWords& words, int max_results,
                                                 const std::function<bool(int64_t)>& admit) const {
  // Accumulate sum_common (|q_i| + |d_i| - |q_i - d_i|) per entry through the inverted files.
  std::unordered_map<int64_t, double> common;
  common.reserve(entries_.size());
  for (const auto& [word, q] : words.bow) {
    if (word >= static_cast<int>(inverted_.size())) continue;
    for (const Posting& p : inverted_[word]) {
      common[p.id] += std::abs(q) + std::abs(p.weight) - std::abs(q - p.weight);
    }
  }
  std::vector<DatabaseHit> hits;
  hits.reserve(common.size());
  for (const auto& [id, sum] : common) {
    if (admit && !admit(id)) continue;
    hits.push_back({id, sum / 2.0});
  }
  // Ordered by score, then id: independent of the hash map's iteration order.
  auto better = [](const DatabaseHit& a, const DatabaseHit& b) {
    return a.score != b.score ? a.score > b.score : a.id < b.id;
  };
  const size_t keep = std::min<size_t>(hits.size(), std::max(0, max_results));
  std::partial_sort(hits.begin(), hits.begin() + keep, hits.end(), better);
  hits.resize(keep);
  return hits;
}

}  // namespace vismap::loop
