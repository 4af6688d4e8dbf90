#include "pipeline/features/kd_forest.h"

#include <algorithm>
#include <numeric>
#include <utility>

#include "pipeline/features/descriptor_distance.h"

namespace vismap::features {
namespace {

// xorshift32: small, explicit state, identical everywhere.
uint32_t NextRandom(uint32_t* state) {
  uint32_t x = *state;
  x ^= x << 13;
  x ^= x >> 17;
  x ^= x << 5;
  *state = x;
  return x;
}

constexpr int kSampleForMean = 100;  // FLANN's SAMPLE_MEAN
constexpr int kTopDimensions = 5;    // FLANN's RAND_DIM

}  // namespace

KdForest::KdForest(const cv::Mat& data, int trees, uint32_t seed, int leaf_size)
    : data_(data), leaf_size_(std::max(1, leaf_size)) {
  uint32_t state = seed * 2654435761u + 0x9e3779b9u;
  if (state == 0) state = 1;
  order_.resize(trees);
  for (int t = 0; t < trees; ++t) {
    std::vector<int>& order = order_[t];
    order.resize(data.rows);
    std::iota(order.begin(), order.end(), 0);
    for (int i = data.rows - 1; i > 0; --i) std::swap(order[i], order[NextRandom(&state) % (i + 1)]);
    roots_.push_back(data.rows > 0 ? Build(t, 0, data.rows, &state) : -1);
  }
}

int KdForest::Build(int tree, int begin, int end, uint32_t* rng_state) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  std::vector<int>& order = order_[tree];
  if (end - begin <= leaf_size_) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  const int dims = data_.cols;
  // Mean and variance per dimension over (up to) the first 100 points of this node.
  const int sample = std::min(end - begin, kSampleForMean);
  // Float sums over the dimension (inner loop) vectorize; 100 samples keep them accurate.
  std::vector<float>& mean = mean_scratch_;
  std::vector<float>& var = var_scratch_;
  mean.assign(dims, 0.f);
  var.assign(dims, 0.f);
  for (int i = 0; i < sample; ++i) {
    const float* p = data_.ptr<float>(order[begin + i]);
    for (int d = 0; d < dims; ++d) mean[d] += p[d];
  }
  for (float& m : mean) m /= static_cast<float>(sample);
  for (int i = 0; i < sample; ++i) {
    const float* p = data_.ptr<float>(order[begin + i]);
    for (int d = 0; d < dims; ++d) var[d] += (p[d] - mean[d]) * (p[d] - mean[d]);
  }
  std::vector<int>& by_var = dim_scratch_;
  by_var.resize(dims);
  std::iota(by_var.begin(), by_var.end(), 0);
  const int top = std::min(kTopDimensions, dims);
  std::partial_sort(by_var.begin(), by_var.begin() + top, by_var.end(), [&](int a, int b) {
    return var[a] != var[b] ? var[a] > var[b] : a < b;
  });
  const int dim = by_var[NextRandom(rng_state) % top];
  float split = mean[dim];
  auto middle = std::partition(order.begin() + begin, order.begin() + end,
                               [&](int row) { return data_.ptr<float>(row)[dim] < split; });
  int mid = static_cast<int>(middle - order.begin());
  if (mid == begin || mid == end) {  // all on one side (ties): split by count instead
    mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int a, int b) { return data_.ptr<float>(a)[dim] < data_.ptr<float>(b)[dim]; });
    split = data_.ptr<float>(order[mid])[dim];
  }
  const int left = Build(tree, begin, mid, rng_state);
  const int right = Build(tree, mid, end, rng_state);
  Node& node = nodes_[id];
  node.dim = dim;
  node.split = split;
  node.child[0] = left;
  node.child[1] = right;
  return id;
}

void KdForest::Knn(const float* query, int k, int checks, std::vector<KdForestNeighbor>* out,
                   std::vector<uint32_t>* stamp, uint32_t* stamp_id) const {
  out->clear();
  if (k <= 0 || data_.rows == 0) return;
  if (stamp->size() != static_cast<size_t>(data_.rows)) stamp->assign(data_.rows, 0u);
  if (++*stamp_id == 0) {  // wrapped: clear so old stamps cannot collide
    std::fill(stamp->begin(), stamp->end(), 0u);
    *stamp_id = 1;
  }
  const uint32_t current = *stamp_id;
  const int dims = data_.cols;
  // Branches waiting to be explored: (bound, node), smallest bound first; ties by node id.
  std::vector<std::pair<float, int>> heap;
  heap.reserve(64);
  auto greater = [](const std::pair<float, int>& a, const std::pair<float, int>& b) { return a > b; };
  int compared = 0;
  auto worst = [&] { return static_cast<int>(out->size()) < k ? 3.4e38f : out->back().squared_distance; };
  auto descend = [&](int tree, int node_id, float bound) {
    while (nodes_[node_id].dim >= 0) {
      const Node& node = nodes_[node_id];
      const float diff = query[node.dim] - node.split;
      const int near = diff < 0.f ? 0 : 1;
      const float far_bound = bound + diff * diff;  // FLANN's accumulated plane distance
      if (far_bound < worst()) {
        heap.emplace_back(far_bound, node.child[1 - near] * 64 + tree);
        std::push_heap(heap.begin(), heap.end(), greater);
      }
      node_id = node.child[near];
    }
    const Node& leaf = nodes_[node_id];
    const std::vector<int>& order = order_[tree];
    for (int i = leaf.begin; i < leaf.end; ++i) {
      const int row = order[i];
      if ((*stamp)[row] == current) continue;
      (*stamp)[row] = current;
      ++compared;
      const float d = SquaredL2(query, data_.ptr<float>(row), dims);
      if (d >= worst()) continue;
      KdForestNeighbor n{row, d};
      auto it = std::upper_bound(out->begin(), out->end(), n, [](const KdForestNeighbor& a, const KdForestNeighbor& b) {
        return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance : a.index < b.index;
      });
      out->insert(it, n);
      if (static_cast<int>(out->size()) > k) out->pop_back();
    }
  };
  for (int t = 0; t < static_cast<int>(roots_.size()); ++t) descend(t, roots_[t], 0.f);
  while (!heap.empty() && (compared < checks || static_cast<int>(out->size()) < k)) {
    std::pop_heap(heap.begin(), heap.end(), greater);
    const auto [bound, code] = heap.back();
    heap.pop_back();
    if (bound >= worst()) continue;
    descend(code % 64, code / 64, bound);
  }
}

}  // namespace vismap::features
