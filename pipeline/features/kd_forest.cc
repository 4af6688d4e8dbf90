#include "pipeline/features/kd_forest.h"

#include <algorithm>
#include <numeric>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

using Branch = KdForest::Scratch::Branch;

// (bound, code) lexicographic: a total order (codes are unique within a query), so the pop
// sequence does not depend on how the heap is implemented. Bitwise operators: one
// unpredictable branch at the caller instead of up to three here.
inline bool Before(const Branch& a, const Branch& b) {
  return (a.bound < b.bound) | ((a.bound == b.bound) & (a.code < b.code));
}

void PushBranch(std::vector<Branch>* heap, Branch branch) {
  heap->push_back(branch);
  Branch* h = heap->data();
  size_t i = heap->size() - 1;
  while (i > 0) {
    const size_t parent = (i - 1) / 2;
    if (!Before(branch, h[parent])) break;
    h[i] = h[parent];
    i = parent;
  }
  h[i] = branch;
}

Branch PopBranch(std::vector<Branch>* heap) {
  Branch* h = heap->data();
  const Branch top = h[0];
  const Branch last = heap->back();
  heap->pop_back();
  const size_t n = heap->size();
  if (n == 0) return top;
  size_t i = 0;
  for (;;) {
    size_t child = 2 * i + 1;
    if (child >= n) break;
    if (child + 1 < n && Before(h[child + 1], h[child])) ++child;
    if (!Before(h[child], last)) break;
    h[i] = h[child];
    i = child;
  }
  h[i] = last;
  return top;
}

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
  // Float sums, each dimension's over the samples in order (100 samples keep them accurate).
  // Blocks of 16 dimensions are summed over all samples at once so the 16 running sums stay
  // in registers; the order of every sum is that of a sample-by-sample loop.
  std::vector<float>& mean = mean_scratch_;
  std::vector<float>& var = var_scratch_;
  mean.assign(dims, 0.f);
  var.assign(dims, 0.f);
  const float* base = data_.ptr<float>();
  const size_t stride = data_.step1();
  const int* rows = order.data() + begin;
  constexpr int kBlock = 16;
  int d0 = 0;
#if defined(__SSE2__)
  // (The compiler does not keep the block's sums in registers by itself.)
  const __m128 count = _mm_set1_ps(static_cast<float>(sample));
  for (; d0 + kBlock <= dims; d0 += kBlock) {
    __m128 sum[4] = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
    for (int i = 0; i < sample; ++i) {
      const float* p = base + rows[i] * stride + d0;
      for (int j = 0; j < 4; ++j) sum[j] = _mm_add_ps(sum[j], _mm_loadu_ps(p + 4 * j));
    }
    __m128 m[4], sq[4];
    for (int j = 0; j < 4; ++j) m[j] = _mm_div_ps(sum[j], count), sq[j] = _mm_setzero_ps();
    for (int i = 0; i < sample; ++i) {
      const float* p = base + rows[i] * stride + d0;
      for (int j = 0; j < 4; ++j) {
        const __m128 x = _mm_sub_ps(_mm_loadu_ps(p + 4 * j), m[j]);
        sq[j] = _mm_add_ps(sq[j], _mm_mul_ps(x, x));
      }
    }
    for (int j = 0; j < 4; ++j)
      _mm_storeu_ps(&mean[d0 + 4 * j], m[j]), _mm_storeu_ps(&var[d0 + 4 * j], sq[j]);
  }
#else
  for (; d0 + kBlock <= dims; d0 += kBlock) {
    float sum[kBlock] = {};
    for (int i = 0; i < sample; ++i) {
      const float* p = base + rows[i] * stride + d0;
      for (int j = 0; j < kBlock; ++j) sum[j] += p[j];
    }
    float m[kBlock], sq[kBlock] = {};
    for (int j = 0; j < kBlock; ++j) m[j] = sum[j] / static_cast<float>(sample);
    for (int i = 0; i < sample; ++i) {
      const float* p = base + rows[i] * stride + d0;
      for (int j = 0; j < kBlock; ++j) sq[j] += (p[j] - m[j]) * (p[j] - m[j]);
    }
    for (int j = 0; j < kBlock; ++j) mean[d0 + j] = m[j], var[d0 + j] = sq[j];
  }
#endif
  for (int d = d0; d < dims; ++d) {  // the dimensions past the last whole block
    for (int i = 0; i < sample; ++i) mean[d] += base[rows[i] * stride + d];
    mean[d] /= static_cast<float>(sample);
    for (int i = 0; i < sample; ++i) {
      const float x = base[rows[i] * stride + d] - mean[d];
      var[d] += x * x;
    }
  }
  // The `top` dimensions of highest variance, highest first (ties: lower index), by
  // insertion into a short sorted list.
  int by_var[kTopDimensions];
  const int top = std::min(kTopDimensions, dims);
  int filled = 0;
  for (int d = 0; d < dims; ++d) {
    if (filled == top && !(var[d] > var[by_var[top - 1]])) continue;
    int at = filled < top ? filled++ : top - 1;
    while (at > 0 && var[d] > var[by_var[at - 1]]) {
      by_var[at] = by_var[at - 1];
      --at;
    }
    by_var[at] = d;
  }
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
                   Scratch* scratch) const {
  out->clear();
  if (k <= 0 || data_.rows == 0) return;
  std::vector<uint32_t>& stamp = scratch->stamp;
  if (stamp.size() != static_cast<size_t>(data_.rows)) stamp.assign(data_.rows, 0u);
  if (++scratch->stamp_id == 0) {  // wrapped: clear so old stamps cannot collide
    std::fill(stamp.begin(), stamp.end(), 0u);
    scratch->stamp_id = 1;
  }
  const uint32_t current = scratch->stamp_id;
  const int dims = data_.cols;
  // Branches waiting to be explored, smallest bound first; ties by code.
  std::vector<Branch>& heap = scratch->branches;
  heap.clear();
  int compared = 0;
  float worst = 3.4e38f;  // the k-th distance so far (a huge value until there are k)
  auto descend = [&](int tree, int node_id, float bound) {
    while (nodes_[node_id].dim >= 0) {
      const Node& node = nodes_[node_id];
      const float diff = query[node.dim] - node.split;
      const int near = diff < 0.f ? 0 : 1;
      const float far_bound = bound + diff * diff;  // FLANN's accumulated plane distance
      if (far_bound < worst) PushBranch(&heap, {far_bound, node.child[1 - near] * 64 + tree});
      node_id = node.child[near];
    }
    const Node& leaf = nodes_[node_id];
    const int* order = order_[tree].data();
    for (int i = leaf.begin; i < leaf.end; ++i) {
      const int row = order[i];
      if (stamp[row] == current) continue;
      stamp[row] = current;
      ++compared;
      const float d = SquaredL2(query, data_.ptr<float>(row), dims);
      if (d >= worst) continue;
      const KdForestNeighbor n{row, d};
      auto it = std::upper_bound(
          out->begin(), out->end(), n, [](const KdForestNeighbor& a, const KdForestNeighbor& b) {
            return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance
                                                            : a.index < b.index;
          });
      out->insert(it, n);
      if (static_cast<int>(out->size()) > k) out->pop_back();
      if (static_cast<int>(out->size()) == k) worst = out->back().squared_distance;
    }
  };
  for (int t = 0; t < static_cast<int>(roots_.size()); ++t) descend(t, roots_[t], 0.f);
  while (!heap.empty() && (compared < checks || static_cast<int>(out->size()) < k)) {
    const Branch next = PopBranch(&heap);
    if (next.bound >= worst) continue;
    descend(next.code % 64, next.code / 64, next.bound);
  }
}

}  // namespace vismap::features
