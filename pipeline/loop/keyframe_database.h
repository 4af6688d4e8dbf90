// The image database of the vocabulary tree (Nistér & Stewénius, CVPR 2006, §4 and §5):
// inverted files, one per word, holding (entry, weight) of every inserted image that has the
// word, so a query touches only the images that share a word with it.
//
//   KeyframeDatabase db(&tree);
//   db.Add(7, words);                                    // an id the caller chooses
//   std::vector<DatabaseHit> hits = db.Query(words, 5, [](int64_t id) { return id < 3; });
//     // the 5 best-scoring entries the filter admits, best first (ties: lower id first)
// Score of a query q and an entry d: 1 - |q - d|_1 / 2 computed from the common words only
// (Nistér Eq. 5 rewritten for the L1 norm: |q - d|_1 = 2 + sum_common (|q_i - d_i| - |q_i| - |d_i|)),
// equal to Score(q, d) in vocabulary_tree.h. Query + insert cost O(sum over the query's words
// of the inverted file length), not O(entries).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "pipeline/loop/vocabulary_tree.h"

namespace vismap::loop {

struct DatabaseHit {
  int64_t id = -1;
  double score = 0.0;
};

class KeyframeDatabase {
 public:
  explicit KeyframeDatabase(const VocabularyTree* tree) : tree_(tree) {}

  // VISMAP_CHECK: the id was not added before.
  void Add(int64_t id, const ImageWords& words);
  // The `max_results` best entries admitted by `admit` (all when null).
  std::vector<DatabaseHit> Query(const ImageWords& words, int max_results,
                                 const std::function<bool(int64_t)>& admit = nullptr) const;
  bool Has(int64_t id) const { return entries_.count(id) > 0; }
  const ImageWords& words(int64_t id) const;
  int size() const { return static_cast<int>(entries_.size()); }
  const VocabularyTree& tree() const { return *tree_; }

 private:
  struct Posting {
    int64_t id;
    double weight;
  };
  const VocabularyTree* tree_;
  std::map<int64_t, ImageWords> entries_;
  std::vector<std::vector<Posting>> inverted_;  // per word, in insertion order
};

}  // namespace vismap::loop
