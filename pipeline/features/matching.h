// Descriptor matching (thesis §3.2.2): nearest neighbours in Euclidean distance, by
// randomized kd-trees (Silpa-Anan & Hartley 2008 / Muja & Lowe 2009; `checks` points
// compared) — our seeded implementation (kd_forest.h, the default) or the FLANN library —
// or by exact brute force (the reference), with Lowe's ratio test (IJCV 2004), an optional mutual (cross) check and
// SURF's Laplacian-sign pre-filter (Bay et al. 2008, §4.3: only keypoints of the same sign
// are compared).
//
// API note:
//   MatchOptions opt;                      // kd-forest, ratio 0.8, mutual, Laplacian on
//   std::vector<DescriptorMatch> m = MatchDescriptors(desc_a, desc_b, opt, &lap_a, &lap_b);
//     // desc_*: CV_32F, one row per keypoint; lap_*: +1/-1 per row or nullptr (no pre-filter).
//   Output ordered by query index.
//   DescriptorIndex: build once over a set, query many times (e.g. map points).
//
// Determinism: kKdForest (seeded) and kBruteForce give the same matches on every run.
// Debian's FLANN 1.9 shuffles points while building its trees with std::random_device
// (flann/algorithms/kdtree_index.h), so approximate kFlann results can differ from run to
// run; kFlann with checks <= 0 searches exhaustively (exact, deterministic, slower).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace vismap::features {

class KdForest;

enum class MatcherType { kKdForest, kFlann, kBruteForce };

struct MatchOptions {
  MatcherType matcher = MatcherType::kKdForest;
  int flann_trees = 4;         // randomized kd-trees (kKdForest and kFlann)
  int flann_checks = 64;       // points compared per query; <= 0: exhaustive (exact)
  uint32_t seed = 0;           // kKdForest: seed of the trees
  double ratio = 0.8;          // Lowe's ratio d1 / d2 must be below this; >= 1 disables
  double max_distance = 1e30;  // absolute bound on d1
  bool mutual = true;          // keep a -> b only if b's nearest neighbour in a is a
  bool laplacian = true;       // compare only keypoints of the same Laplacian sign

  bool Check(std::string* error) const;
};

struct DescriptorMatch {
  int query = -1;               // row in the first set
  int train = -1;               // row in the second set
  float distance = 0.f;         // Euclidean
  float second_distance = 0.f;  // to the second nearest (inf when there is none)
};

struct Neighbor {
  int index = -1;
  float distance = 0.f;  // Euclidean
};

// Nearest-neighbour index over a fixed set of descriptors (rows of a CV_32F matrix).
class DescriptorIndex {
 public:
  DescriptorIndex(const cv::Mat& descriptors, const MatchOptions& options);
  ~DescriptorIndex();
  DescriptorIndex(const DescriptorIndex&) = delete;
  DescriptorIndex& operator=(const DescriptorIndex&) = delete;

  int size() const { return data_.rows; }
  // The k nearest rows to `query` (a 1 x dims CV_32F row), nearest first; fewer when the
  // set is smaller than k.
  std::vector<Neighbor> Knn(const float* query, int k) const;
  // The same for every row of `queries` (CV_32F, same length): one search call, much faster.
  std::vector<std::vector<Neighbor>> KnnBatch(const cv::Mat& queries, int k) const;

 private:
  struct Flann;
  cv::Mat data_;
  MatchOptions options_;
  std::unique_ptr<Flann> flann_;
  std::unique_ptr<KdForest> forest_;
};

std::vector<DescriptorMatch> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                              const MatchOptions& options,
                                              const std::vector<int8_t>* query_laplacian = nullptr,
                                              const std::vector<int8_t>* train_laplacian = nullptr);

}  // namespace vismap::features
