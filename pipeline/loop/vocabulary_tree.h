// The vocabulary tree of Nistér & Stewénius, "Scalable Recognition with a Vocabulary Tree",
// CVPR 2006 (thesis §4.3): hierarchical k-means over SURF descriptors, TF-IDF weighted
// bag-of-words vectors, scored by the L1 distance of L1-normalized vectors.
//
// API note (loop detector, relocalizer, `vismap vocab train`):
//   VocabularyOptions opt;                       // k = 10, L = 4, seed 1
//   VocabularyTree tree = VocabularyTree::Train(documents, opt);
//     // documents: one TrainingDocument per image (its descriptor rows, 64 floats each)
//   tree.Save("vocab.bin");  VocabularyTree t = VocabularyTree::Load("vocab.bin");
//   ImageWords w = tree.Transform(descriptors, n);   // BoW vector + direct index
//   double s = Score(w.bow, other.bow);               // 1 - |q - d|_1 / 2, in [0, 1]
// The database of keyframes (inverted files) is keyframe_database.h.
//
// Training: the root's descriptors are split into k clusters by k-means (k-means++ seeding,
// Arthur & Vassilvitskii 2007, then Lloyd iterations), each cluster recursively, down to depth
// L; a cluster with fewer than k descriptors (or at depth L) is a leaf = a word. The random
// generator of each node is seeded from (seed, node id), so the tree does not depend on the
// order in which nodes are built, and the assignment step (the only parallel part, `threads`
// workers) writes one label per descriptor: the tree is the same for any thread count.
//
// Weights (Nistér Eq. 4): w_i = ln(N / N_i), N the number of training documents and N_i the
// number of those with at least one descriptor in word i; words no document reached get
// ln(N) (rare). Only the leaves (words) are scored; the paper's hierarchical scoring over
// inner nodes is not used (leaves-only is what DBoW2 and ORB-SLAM use as well).
// Vector of an image: q_i = n_i w_i (n_i descriptors in word i), normalized to |q|_1 = 1
// (Nistér Eq. 3-5, L1 norm). Score: Nistér's |q - d|_1 = 2 - sum over common words of
// (|q_i| + |d_i| - |q_i - d_i|), reported as 1 - |q - d|_1 / 2 (1: same vector, 0: disjoint).
//
// Direct index: for every descriptor of an image, its node at `direct_index_level` (1 = a
// child of the root; a leaf above that level stands for itself). Descriptor matching in
// verification compares only descriptors under the same node.
//
// File: the binary artifact container of pipeline/core/artifact.h, magic "VMVOCAB1",
// version kVocabularyVersion; a missing, truncated or corrupt file is an InputError naming it.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "pipeline/core/config.h"

namespace vismap::loop {

constexpr uint32_t kVocabularyVersion = 1;

struct VocabularyOptions {
  int branching = 10;  // k
  int depth = 4;       // L: at most k^L words
  int kmeans_iterations = 10;
  uint64_t seed = 1;
  int threads = 1;                        // workers of the assignment step (result independent)
  int max_training_descriptors = 300000;  // evenly strided subsample above this (0: all)
  int direct_index_level = 2;             // level of the direct index (1..depth)

  bool Check(std::string* error) const;
  static VocabularyOptions FromJson(JsonFields fields);
  Json ToJson() const;
};

// The descriptors of one training image: rows of `dims` floats.
struct TrainingDocument {
  std::vector<float> descriptors;
};

// Sparse TF-IDF vector: word -> weight, L1-normalized.
using BowVector = std::map<int, double>;

struct ImageWords {
  BowVector bow;
  std::vector<int> direct_node;  // per descriptor, its node at the direct index level
};

// 1 - |a - b|_1 / 2 of two L1-normalized vectors.
double Score(const BowVector& a, const BowVector& b);

class VocabularyTree {
 public:
  VocabularyTree() = default;

  // VISMAP_CHECK: options valid, every document's descriptor count a multiple of dims.
  static VocabularyTree Train(const std::vector<TrainingDocument>& documents, int dims,
                              const VocabularyOptions& options);
  void Save(const std::string& path) const;
  static VocabularyTree Load(const std::string& path);

  // The word (leaf) of one descriptor, and (when not null) its node at the direct index level.
  int Quantize(const float* descriptor, int* direct_node = nullptr) const;
  // BoW vector and direct index of n descriptor rows.
  ImageWords Transform(const float* descriptors, int n) const;

  int dims() const { return dims_; }
  int num_words() const { return static_cast<int>(word_weight_.size()); }
  int num_nodes() const { return static_cast<int>(first_child_.size()); }
  int direct_index_level() const { return direct_index_level_; }
  const VocabularyOptions& options() const { return options_; }
  double word_weight(int word) const { return word_weight_[word]; }
  // FNV-1a of the saved payload: identifies the tree in manifests.
  std::string Hash() const;

 private:
  std::string Serialize() const;
  static VocabularyTree Parse(const std::string& payload, const std::string& source);

  VocabularyOptions options_;
  int dims_ = 0;
  int direct_index_level_ = 0;
  // Node 0 is the root. Children of node i: first_child_[i] .. + num_children_[i] - 1
  // (consecutive); leaves have num_children_ 0 and a word id.
  std::vector<int> first_child_;
  std::vector<int> num_children_;
  std::vector<int> level_;
  std::vector<int> word_of_node_;  // -1 for inner nodes
  std::vector<float> centers_;     // num_nodes x dims (the root's is unused)
  std::vector<double> word_weight_;
};

}  // namespace vismap::loop
