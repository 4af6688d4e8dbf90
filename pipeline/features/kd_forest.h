// Randomized kd-trees for approximate nearest neighbours in descriptor space (Silpa-Anan &
// Hartley, CVPR 2008; the algorithm of FLANN's KDTreeIndex, Muja & Lowe, VISAPP 2009),
// written here so that the trees come from an explicit seed: the same data, options and
// seed give the same neighbours on every run (Debian's FLANN seeds from std::random_device).
//
// Each tree splits at the mean of a dimension drawn at random among the five of highest
// variance; a query descends every tree, keeps the unexplored branches in one priority
// queue ordered by their (accumulated) distance to the splitting planes, and stops after
// `checks` points have been compared.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace vismap::features {

struct KdForestNeighbor {
  int index = -1;
  float squared_distance = 0.f;
};

class KdForest {
 public:
  // `data`: CV_32F continuous rows (kept by reference: it must outlive the forest).
  KdForest(const cv::Mat& data, int trees, uint32_t seed, int leaf_size = 8);

  // Per-caller buffers reused between queries (so the forest itself stays const and a
  // query allocates nothing once they have grown).
  struct Scratch {
    std::vector<uint32_t> stamp;  // per row: the id of the last query that compared it
    uint32_t stamp_id = 0;
    struct Branch {
      float bound;  // accumulated squared distance to the splitting planes
      int code;     // node * 64 + tree
    };
    std::vector<Branch> branches;  // binary min-heap of unexplored branches
  };

  // Up to k neighbours, nearest first; at most `checks` points compared (checks > 0).
  void Knn(const float* query, int k, int checks, std::vector<KdForestNeighbor>* out, Scratch* scratch) const;

 private:
  struct Node {
    int dim = -1;  // -1: leaf
    float split = 0.f;
    int child[2] = {-1, -1};
    int begin = 0, end = 0;  // leaf: points order_[tree][begin, end)
  };
  int Build(int tree, int begin, int end, uint32_t* rng_state);

  const cv::Mat& data_;
  int leaf_size_;
  std::vector<Node> nodes_;
  std::vector<int> roots_;
  std::vector<std::vector<int>> order_;            // per tree, a permutation of the rows
  std::vector<float> mean_scratch_, var_scratch_;  // build-time buffers, reused per node
};

}  // namespace vismap::features
