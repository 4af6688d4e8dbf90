#include "pipeline/features/matching.h"

#include <algorithm>
#include <cmath>
#include <flann/flann.hpp>
#include <limits>

#include "pipeline/core/errors.h"
#include "pipeline/features/descriptor_distance.h"
#include "pipeline/features/kd_forest.h"

namespace vismap::features {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

void CheckDescriptors(const cv::Mat& d, const char* what) {
  if (d.empty()) return;
  if (d.type() != CV_32F || !d.isContinuous())
    throw InputError(std::string("MatchDescriptors: ") + what +
                     " descriptors must be a continuous CV_32F matrix");
}

struct TwoNearest {
  int index = -1;
  float d1 = kInf, d2 = kInf;  // Euclidean
};

// Rows of `set` grouped by Laplacian sign (one group when the pre-filter is off).
std::vector<std::vector<int>> Groups(int rows, const std::vector<int8_t>* laplacian, bool use) {
  if (!use || laplacian == nullptr) {
    std::vector<int> all(rows);
    for (int i = 0; i < rows; ++i) all[i] = i;
    return {all, {}};
  }
  std::vector<std::vector<int>> groups(2);
  for (int i = 0; i < rows; ++i) groups[(*laplacian)[i] >= 0 ? 0 : 1].push_back(i);
  return groups;
}

cv::Mat SelectRows(const cv::Mat& m, const std::vector<int>& rows) {
  cv::Mat out(static_cast<int>(rows.size()), m.cols, CV_32F);
  for (size_t i = 0; i < rows.size(); ++i) m.row(rows[i]).copyTo(out.row(static_cast<int>(i)));
  return out;
}

// Exact: every query-train distance of the same group once, giving both the query's two
// nearest (forward) and each train row's nearest query (backward, for the mutual check).
void BruteForceBoth(const cv::Mat& query, const cv::Mat& train, const std::vector<int8_t>* q_lap,
                    const std::vector<int8_t>* t_lap, const MatchOptions& options,
                    std::vector<TwoNearest>* forward, std::vector<TwoNearest>* backward) {
  forward->assign(query.rows, TwoNearest());
  backward->assign(train.rows, TwoNearest());
  const bool use = options.laplacian && q_lap && t_lap;
  const auto q_groups = Groups(query.rows, q_lap, use);
  const auto t_groups = Groups(train.rows, t_lap, use);
  for (size_t g = 0; g < q_groups.size(); ++g)
    for (int qi : q_groups[g]) {
      const float* q = query.ptr<float>(qi);
      TwoNearest& f = (*forward)[qi];
      for (int ti : t_groups[g]) {
        const float d = SquaredL2(q, train.ptr<float>(ti), train.cols);
        if (d < f.d1) {
          f.d2 = f.d1;
          f.d1 = d;
          f.index = ti;
        } else if (d < f.d2) {
          f.d2 = d;
        }
        TwoNearest& b = (*backward)[ti];
        if (d < b.d1) {
          b.d1 = d;
          b.index = qi;
        }
      }
    }
  for (TwoNearest& f : *forward) f.d1 = std::sqrt(f.d1), f.d2 = std::sqrt(f.d2);
}

// For every row of `query` (or only those flagged in `wanted`, when given; the others keep
// index -1), its two nearest rows of `train` of the same group.
std::vector<TwoNearest> NearestTwo(const cv::Mat& query, const cv::Mat& train,
                                   const std::vector<int8_t>* q_lap, const std::vector<int8_t>* t_lap,
                                   const MatchOptions& options, const std::vector<char>* wanted = nullptr) {
  std::vector<TwoNearest> result(query.rows);
  const bool use = options.laplacian && q_lap && t_lap;
  auto q_groups = Groups(query.rows, q_lap, use);
  const auto t_groups = Groups(train.rows, t_lap, use);
  if (wanted)
    for (std::vector<int>& group : q_groups)
      group.erase(std::remove_if(group.begin(), group.end(), [&](int row) { return !(*wanted)[row]; }),
                  group.end());
  for (size_t g = 0; g < q_groups.size(); ++g) {
    if (q_groups[g].empty() || t_groups[g].empty()) continue;
    if (options.matcher == MatcherType::kBruteForce) {
      for (int qi : q_groups[g]) {
        const float* q = query.ptr<float>(qi);
        TwoNearest& best = result[qi];
        float b1 = kInf, b2 = kInf;
        for (int ti : t_groups[g]) {
          const float d = SquaredL2(q, train.ptr<float>(ti), train.cols);
          if (d < b1) {
            b2 = b1;
            b1 = d;
            best.index = ti;
          } else if (d < b2) {
            b2 = d;
          }
        }
        best.d1 = std::sqrt(b1);
        best.d2 = std::sqrt(b2);
      }
      continue;
    }
    const DescriptorIndex index(SelectRows(train, t_groups[g]), options);
    const std::vector<std::vector<Neighbor>> all = index.KnnBatch(SelectRows(query, q_groups[g]), 2);
    for (size_t k = 0; k < q_groups[g].size(); ++k) {
      const std::vector<Neighbor>& nn = all[k];
      if (nn.empty()) continue;
      TwoNearest& r = result[q_groups[g][k]];
      r.index = t_groups[g][nn[0].index];
      r.d1 = nn[0].distance;
      r.d2 = nn.size() > 1 ? nn[1].distance : kInf;
    }
  }
  return result;
}

// The filters of one query's match on its own: a neighbour, the distance bound, Lowe's ratio.
bool PassesOwnFilters(const TwoNearest& f, const MatchOptions& options) {
  if (f.index < 0 || f.d1 > options.max_distance) return false;
  return !(options.ratio < 1.0 && std::isfinite(f.d2) && !(f.d1 < options.ratio * f.d2));
}

}  // namespace

struct DescriptorIndex::Flann {
  flann::Index<flann::L2<float>> index;
  explicit Flann(const flann::Matrix<float>& data, int trees) : index(data, flann::KDTreeIndexParams(trees)) {
    index.buildIndex();
  }
};

bool MatchOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (flann_trees < 1 || flann_trees > 64) return fail("matching.flann_trees must be in 1..64");
  if (!(ratio > 0.0)) return fail("matching.ratio must be > 0");
  if (!(max_distance > 0.0)) return fail("matching.max_distance must be > 0");
  return true;
}

DescriptorIndex::DescriptorIndex(const cv::Mat& descriptors, const MatchOptions& options)
    : options_(options) {
  CheckDescriptors(descriptors, "indexed");
  data_ = descriptors.clone();  // FLANN keeps a pointer to the rows
  if (options_.matcher == MatcherType::kFlann && data_.rows > 0)
    flann_ = std::make_unique<Flann>(flann::Matrix<float>(data_.ptr<float>(), data_.rows, data_.cols),
                                     options_.flann_trees);
  if (options_.matcher == MatcherType::kKdForest && options_.flann_checks > 0 && data_.rows > 0)
    forest_ = std::make_unique<KdForest>(data_, options_.flann_trees, options_.seed);
}

DescriptorIndex::~DescriptorIndex() = default;

std::vector<Neighbor> DescriptorIndex::Knn(const float* query, int k) const {
  std::vector<Neighbor> out;
  k = std::min(k, data_.rows);
  if (k <= 0) return out;
  if (forest_) {
    KdForest::Scratch scratch;
    std::vector<KdForestNeighbor> nn;
    forest_->Knn(query, k, options_.flann_checks, &nn, &scratch);
    for (const KdForestNeighbor& n : nn) out.push_back({n.index, std::sqrt(n.squared_distance)});
    return out;
  }
  if (flann_) {
    std::vector<size_t> indices(k);
    std::vector<float> dists(k);
    flann::Matrix<size_t> index_m(indices.data(), 1, k);
    flann::Matrix<float> dist_m(dists.data(), 1, k);
    flann::Matrix<float> query_m(const_cast<float*>(query), 1, data_.cols);
    const int checks = options_.flann_checks > 0 ? options_.flann_checks : flann::FLANN_CHECKS_UNLIMITED;
    flann_->index.knnSearch(query_m, index_m, dist_m, k, flann::SearchParams(checks));
    for (int i = 0; i < k; ++i)
      if (indices[i] < static_cast<size_t>(data_.rows))
        out.push_back({static_cast<int>(indices[i]), std::sqrt(std::max(0.f, dists[i]))});
    return out;
  }
  // Exact: keep the k smallest with a partial insertion sort (k is small).
  for (int i = 0; i < data_.rows; ++i) {
    const float d = SquaredL2(query, data_.ptr<float>(i), data_.cols);
    if (static_cast<int>(out.size()) == k && d >= out.back().distance) continue;
    Neighbor n{i, d};
    auto it = out.begin();
    while (it != out.end() && it->distance <= d) ++it;
    out.insert(it, n);
    if (static_cast<int>(out.size()) > k) out.pop_back();
  }
  for (Neighbor& n : out) n.distance = std::sqrt(n.distance);
  return out;
}

std::vector<std::vector<Neighbor>> DescriptorIndex::KnnBatch(const cv::Mat& queries, int k) const {
  CheckDescriptors(queries, "query");
  std::vector<std::vector<Neighbor>> out(queries.rows);
  k = std::min(k, data_.rows);
  if (k <= 0 || queries.rows == 0) return out;
  VISMAP_CHECK(queries.cols == data_.cols, "query length " << queries.cols << " != " << data_.cols);
  if (forest_) {
    KdForest::Scratch scratch;  // shared by the batch
    std::vector<KdForestNeighbor> nn;
    for (int i = 0; i < queries.rows; ++i) {
      forest_->Knn(queries.ptr<float>(i), k, options_.flann_checks, &nn, &scratch);
      for (const KdForestNeighbor& n : nn) out[i].push_back({n.index, std::sqrt(n.squared_distance)});
    }
    return out;
  }
  if (!flann_) {
    for (int i = 0; i < queries.rows; ++i) out[i] = Knn(queries.ptr<float>(i), k);
    return out;
  }
  // One FLANN call for all queries: per-call overhead dominates single-row searches.
  std::vector<size_t> indices(static_cast<size_t>(queries.rows) * k);
  std::vector<float> dists(indices.size());
  flann::Matrix<size_t> index_m(indices.data(), queries.rows, k);
  flann::Matrix<float> dist_m(dists.data(), queries.rows, k);
  flann::Matrix<float> query_m(const_cast<float*>(queries.ptr<float>()), queries.rows, queries.cols);
  const int checks = options_.flann_checks > 0 ? options_.flann_checks : flann::FLANN_CHECKS_UNLIMITED;
  flann_->index.knnSearch(query_m, index_m, dist_m, k, flann::SearchParams(checks));
  for (int i = 0; i < queries.rows; ++i)
    for (int j = 0; j < k; ++j) {
      const size_t idx = indices[static_cast<size_t>(i) * k + j];
      if (idx < static_cast<size_t>(data_.rows))
        out[i].push_back(
            {static_cast<int>(idx), std::sqrt(std::max(0.f, dists[static_cast<size_t>(i) * k + j]))});
    }
  return out;
}

std::vector<DescriptorMatch> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                              const MatchOptions& options,
                                              const std::vector<int8_t>* query_laplacian,
                                              const std::vector<int8_t>* train_laplacian) {
  std::string error;
  if (!options.Check(&error)) throw InputError("match options: " + error);
  CheckDescriptors(query, "query");
  CheckDescriptors(train, "train");
  std::vector<DescriptorMatch> matches;
  if (query.empty() || train.empty()) return matches;
  if (query.cols != train.cols)
    throw InputError("MatchDescriptors: descriptor lengths differ (" + std::to_string(query.cols) + " vs " +
                     std::to_string(train.cols) + ")");
  VISMAP_CHECK(!query_laplacian || static_cast<int>(query_laplacian->size()) == query.rows,
               "query Laplacian size");
  VISMAP_CHECK(!train_laplacian || static_cast<int>(train_laplacian->size()) == train.rows,
               "train Laplacian size");
  std::vector<TwoNearest> forward, backward;
  if (options.matcher == MatcherType::kBruteForce) {
    BruteForceBoth(query, train, query_laplacian, train_laplacian, options, &forward, &backward);
  } else {
    forward = NearestTwo(query, train, query_laplacian, train_laplacian, options);
    if (options.mutual) {
      // The mutual check reads the backward neighbour only of train rows that some query's
      // match (after its own filters) points to: search only from those.
      std::vector<char> wanted(train.rows, 0);
      for (const TwoNearest& f : forward)
        if (PassesOwnFilters(f, options)) wanted[f.index] = 1;
      backward = NearestTwo(train, query, train_laplacian, query_laplacian, options, &wanted);
    }
  }
  for (int q = 0; q < query.rows; ++q) {
    const TwoNearest& f = forward[q];
    if (!PassesOwnFilters(f, options)) continue;
    if (options.mutual && backward[f.index].index != q) continue;
    matches.push_back({q, f.index, f.d1, f.d2});
  }
  return matches;
}

}  // namespace vismap::features
