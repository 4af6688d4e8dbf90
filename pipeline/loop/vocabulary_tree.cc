#include "pipeline/loop/vocabulary_tree.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <random>
#include <set>
#include <thread>

#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/hash.h"
#include "pipeline/features/descriptor_distance.h"

namespace vismap::loop {

namespace {

constexpr const char* kVocabularyMagic = "VMVOCAB1";

// Uniform double in [0, 1) from a 64-bit generator, the same on every standard library.
double Uniform01(std::mt19937_64* rng) { return static_cast<double>((*rng)() >> 11) * 0x1.0p-53; }

uint64_t NodeSeed(uint64_t seed, int node) {
  Fnv1a64 h;
  h.Update(&seed, sizeof(seed));
  const int64_t n = node;
  h.Update(&n, sizeof(n));
  return h.Digest();
}

// Index of the nearest of `k` centres (rows of `dims` floats), ties to the lower index.
int Nearest(const float* x, const float* centers, int k, int dims, float* distance = nullptr) {
  int best = 0;
  float best_d = std::numeric_limits<float>::infinity();
  for (int c = 0; c < k; ++c) {
    const float d = features::SquaredL2(x, centers + static_cast<size_t>(c) * dims, dims);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  if (distance) *distance = best_d;
  return best;
}

// Runs fn(begin, end) over [0, n) in `threads` contiguous chunks.
template <typename Fn>
void ParallelFor(int n, int threads, Fn fn) {
  threads = std::max(1, std::min(threads, n / 2048 + 1));
  if (threads == 1) {
    fn(0, n);
    return;
  }
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    const int begin = static_cast<int>(static_cast<int64_t>(n) * t / threads);
    const int end = static_cast<int>(static_cast<int64_t>(n) * (t + 1) / threads);
    workers.emplace_back([=] { fn(begin, end); });
  }
  for (std::thread& w : workers) w.join();
}

// k-means over the rows `members` of `data`: k-means++ seeding then Lloyd iterations.
// Returns the centres (k x dims) and sets labels[i] for members[i].
std::vector<float> KMeans(const std::vector<float>& data, int dims, const std::vector<int>& members, int k,
                          int iterations, uint64_t seed, int threads, std::vector<int>* labels) {
  const int n = static_cast<int>(members.size());
  auto row = [&](int i) { return data.data() + static_cast<size_t>(members[i]) * dims; };
  std::mt19937_64 rng(seed);
  std::vector<float> centers(static_cast<size_t>(k) * dims);
  // k-means++: the first centre uniformly, each next one with probability ~ D(x)^2.
  std::vector<double> d2(n, std::numeric_limits<double>::infinity());
  int chosen = static_cast<int>(Uniform01(&rng) * n);
  for (int c = 0; c < k; ++c) {
    std::copy(row(chosen), row(chosen) + dims, centers.begin() + static_cast<size_t>(c) * dims);
    if (c + 1 == k) break;
    double total = 0.0;
    for (int i = 0; i < n; ++i) {
      d2[i] =
          std::min<double>(d2[i], features::SquaredL2(row(i), &centers[static_cast<size_t>(c) * dims], dims));
      total += d2[i];
    }
    if (total <= 0.0) {  // all remaining points coincide with a centre: fewer distinct clusters
      k = c + 1;
      centers.resize(static_cast<size_t>(k) * dims);
      break;
    }
    double target = Uniform01(&rng) * total;
    chosen = n - 1;
    for (int i = 0; i < n; ++i) {
      target -= d2[i];
      if (target < 0.0) {
        chosen = i;
        break;
      }
    }
  }
  labels->assign(n, -1);
  std::vector<double> sums(static_cast<size_t>(k) * dims);
  std::vector<int> counts(k);
  for (int it = 0; it < iterations; ++it) {
    std::vector<int> changed_in(n, 0);
    ParallelFor(n, threads, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) {
        const int label = Nearest(row(i), centers.data(), k, dims);
        changed_in[i] = label != (*labels)[i];
        (*labels)[i] = label;
      }
    });
    const bool changed = std::any_of(changed_in.begin(), changed_in.end(), [](int c) { return c != 0; });
    if (!changed) break;
    std::fill(sums.begin(), sums.end(), 0.0);
    std::fill(counts.begin(), counts.end(), 0);
    for (int i = 0; i < n; ++i) {
      const int c = (*labels)[i];
      ++counts[c];
      const float* x = row(i);
      for (int j = 0; j < dims; ++j) sums[static_cast<size_t>(c) * dims + j] += x[j];
    }
    for (int c = 0; c < k; ++c) {
      if (counts[c] == 0) continue;  // an empty cluster keeps its centre
      for (int j = 0; j < dims; ++j) {
        centers[static_cast<size_t>(c) * dims + j] =
            static_cast<float>(sums[static_cast<size_t>(c) * dims + j] / counts[c]);
      }
    }
  }
  if (labels->front() < 0) {  // zero iterations: assign once
    for (int i = 0; i < n; ++i) (*labels)[i] = Nearest(row(i), centers.data(), k, dims);
  }
  return centers;
}

}  // namespace

bool VocabularyOptions::Check(std::string* error) const {
  if (branching < 2 || branching > 64) {
    *error = "branching must be in [2, 64]";
  } else if (depth < 1 || depth > 8) {
    *error = "depth must be in [1, 8]";
  } else if (std::pow(static_cast<double>(branching), depth) > 2e7) {
    *error = "branching^depth must not exceed 2e7 words";
  } else if (kmeans_iterations < 0) {
    *error = "kmeans_iterations must be >= 0";
  } else if (threads < 1) {
    *error = "threads must be >= 1";
  } else if (max_training_descriptors < 0) {
    *error = "max_training_descriptors must be >= 0";
  } else if (direct_index_level < 1 || direct_index_level > depth) {
    *error = "direct_index_level must be in [1, depth]";
  } else {
    return true;
  }
  return false;
}

VocabularyOptions VocabularyOptions::FromJson(JsonFields f) {
  VocabularyOptions o;
  f.Read("branching", &o.branching);
  f.Read("depth", &o.depth);
  f.Read("kmeans_iterations", &o.kmeans_iterations);
  f.Read("seed", &o.seed);
  f.Read("threads", &o.threads);
  f.Read("max_training_descriptors", &o.max_training_descriptors);
  f.Read("direct_index_level", &o.direct_index_level);
  f.Finish();
  std::string error;
  if (!o.Check(&error)) f.Fail("", error);
  return o;
}

Json VocabularyOptions::ToJson() const {
  return {{"branching", branching},
          {"depth", depth},
          {"kmeans_iterations", kmeans_iterations},
          {"seed", seed},
          {"threads", threads},
          {"max_training_descriptors", max_training_descriptors},
          {"direct_index_level", direct_index_level}};
}

double Score(const BowVector& a, const BowVector& b) {
  // Only common words change |a - b|_1 from |a|_1 + |b|_1 = 2 (Nistér §4, the L1 trick).
  double common = 0.0;
  auto ia = a.begin();
  auto ib = b.begin();
  while (ia != a.end() && ib != b.end()) {
    if (ia->first < ib->first) {
      ++ia;
    } else if (ib->first < ia->first) {
      ++ib;
    } else {
      common += std::abs(ia->second) + std::abs(ib->second) - std::abs(ia->second - ib->second);
      ++ia;
      ++ib;
    }
  }
  return common / 2.0;  // = 1 - |a - b|_1 / 2
}

VocabularyTree VocabularyTree::Train(const std::vector<TrainingDocument>& documents, int dims,
                                     const VocabularyOptions& options) {
  std::string error;
  VISMAP_CHECK(options.Check(&error), error);
  VISMAP_CHECK(dims > 0, "dims must be positive");
  std::vector<float> all;
  for (const TrainingDocument& d : documents) {
    VISMAP_CHECK(d.descriptors.size() % dims == 0, "descriptor count not a multiple of " << dims);
    all.insert(all.end(), d.descriptors.begin(), d.descriptors.end());
  }
  const int64_t total = static_cast<int64_t>(all.size() / dims);
  VISMAP_CHECK(total > 0, "no training descriptors");
  const int64_t used = options.max_training_descriptors > 0
                           ? std::min<int64_t>(total, options.max_training_descriptors)
                           : total;
  std::vector<int> root_members(used);
  for (int64_t i = 0; i < used; ++i) root_members[i] = static_cast<int>(i * total / used);

  VocabularyTree tree;
  tree.options_ = options;
  tree.dims_ = dims;
  tree.direct_index_level_ = options.direct_index_level;
  tree.first_child_ = {-1};
  tree.num_children_ = {0};
  tree.level_ = {0};
  tree.word_of_node_ = {-1};
  tree.centers_.assign(dims, 0.f);
  // Breadth first, so node ids (and the per-node seeds) follow the tree's shape only.
  std::deque<std::pair<int, std::vector<int>>> queue;
  queue.emplace_back(0, std::move(root_members));
  int words = 0;
  while (!queue.empty()) {
    const int node = queue.front().first;
    const std::vector<int> members = std::move(queue.front().second);
    queue.pop_front();
    if (tree.level_[node] >= options.depth || static_cast<int>(members.size()) <= options.branching) {
      tree.word_of_node_[node] = words++;
      continue;
    }
    std::vector<int> labels;
    const std::vector<float> centers =
        KMeans(all, dims, members, options.branching, options.kmeans_iterations, NodeSeed(options.seed, node),
               options.threads, &labels);
    const int k = static_cast<int>(centers.size() / dims);
    std::vector<std::vector<int>> parts(k);
    for (size_t i = 0; i < members.size(); ++i) parts[labels[i]].push_back(members[i]);
    const int first = tree.num_nodes();
    int children = 0;
    for (int c = 0; c < k; ++c) {
      if (parts[c].empty()) continue;
      tree.first_child_.push_back(-1);
      tree.num_children_.push_back(0);
      tree.level_.push_back(tree.level_[node] + 1);
      tree.word_of_node_.push_back(-1);
      tree.centers_.insert(tree.centers_.end(), centers.begin() + static_cast<size_t>(c) * dims,
                           centers.begin() + static_cast<size_t>(c + 1) * dims);
      queue.emplace_back(first + children, std::move(parts[c]));
      ++children;
    }
    if (children <= 1) {  // k-means could not split (identical descriptors): a leaf
      tree.first_child_.resize(first);
      tree.num_children_.resize(first);
      tree.level_.resize(first);
      tree.word_of_node_.resize(first);
      tree.centers_.resize(static_cast<size_t>(first) * dims);
      queue.pop_back();
      tree.word_of_node_[node] = words++;
      continue;
    }
    tree.first_child_[node] = first;
    tree.num_children_[node] = children;
  }
  // IDF over the training documents (Nistér Eq. 4).
  std::vector<int> documents_with(words, 0);
  for (const TrainingDocument& d : documents) {
    std::set<int> seen;
    const int n = static_cast<int>(d.descriptors.size() / dims);
    for (int i = 0; i < n; ++i)
      seen.insert(tree.Quantize(d.descriptors.data() + static_cast<size_t>(i) * dims));
    for (int w : seen) ++documents_with[w];
  }
  const double num_documents = std::max<double>(1.0, static_cast<double>(documents.size()));
  tree.word_weight_.resize(words);
  for (int w = 0; w < words; ++w) {
    tree.word_weight_[w] = std::log(num_documents / std::max(1, documents_with[w]));
  }
  return tree;
}

int VocabularyTree::Quantize(const float* descriptor, int* direct_node) const {
  VISMAP_CHECK(!first_child_.empty(), "empty vocabulary tree");
  int node = 0;
  if (direct_node) *direct_node = 0;
  while (num_children_[node] > 0) {
    const int first = first_child_[node];
    node = first +
           Nearest(descriptor, &centers_[static_cast<size_t>(first) * dims_], num_children_[node], dims_);
    if (direct_node && level_[node] <= direct_index_level_) *direct_node = node;
  }
  return word_of_node_[node];
}

ImageWords VocabularyTree::Transform(const float* descriptors, int n) const {
  ImageWords out;
  out.direct_node.resize(n);
  for (int i = 0; i < n; ++i) {
    const int word = Quantize(descriptors + static_cast<size_t>(i) * dims_, &out.direct_node[i]);
    out.bow[word] += word_weight_[word];
  }
  double norm = 0.0;
  for (const auto& [word, value] : out.bow) norm += std::abs(value);
  if (norm > 0.0) {
    for (auto& [word, value] : out.bow) value /= norm;
  }
  // Words of weight 0 (in every training document) carry no information.
  for (auto it = out.bow.begin(); it != out.bow.end();)
    it = it->second == 0.0 ? out.bow.erase(it) : std::next(it);
  return out;
}

std::string VocabularyTree::Serialize() const {
  ByteWriter w;
  Json options = options_.ToJson();
  options.erase("threads");  // how it was trained, not what it is: the tree is the same for any count
  w.PutString(options.dump());
  w.Put<int32_t>(dims_);
  w.Put<int32_t>(direct_index_level_);
  w.PutVector(first_child_);
  w.PutVector(num_children_);
  w.PutVector(level_);
  w.PutVector(word_of_node_);
  w.PutVector(centers_);
  w.PutVector(word_weight_);
  return w.bytes();
}

VocabularyTree VocabularyTree::Parse(const std::string& payload, const std::string& source) {
  ByteReader r(payload, source);
  VocabularyTree t;
  Json options;
  try {
    options = Json::parse(r.GetString());
    t.options_ = VocabularyOptions::FromJson(JsonFields(options, source, "options"));
  } catch (const Json::exception&) {
    ThrowInputError(source, 0, "malformed vocabulary options");
  }
  t.dims_ = r.Get<int32_t>();
  t.direct_index_level_ = r.Get<int32_t>();
  t.first_child_ = r.GetVector<int>();
  t.num_children_ = r.GetVector<int>();
  t.level_ = r.GetVector<int>();
  t.word_of_node_ = r.GetVector<int>();
  t.centers_ = r.GetVector<float>();
  t.word_weight_ = r.GetVector<double>();
  if (!r.AtEnd()) ThrowInputError(source, 0, "trailing bytes after the vocabulary");
  // Structural checks, so a well-formed but inconsistent file cannot make Quantize read out
  // of bounds.
  const size_t n = t.first_child_.size();
  bool ok = n > 0 && t.dims_ > 0 && t.num_children_.size() == n && t.level_.size() == n &&
            t.word_of_node_.size() == n && t.centers_.size() == n * static_cast<size_t>(t.dims_);
  for (size_t i = 0; ok && i < n; ++i) {
    if (t.num_children_[i] > 0) {
      ok = t.first_child_[i] > static_cast<int>(i) &&
           t.first_child_[i] + t.num_children_[i] <= static_cast<int>(n);
    } else {
      ok = t.word_of_node_[i] >= 0 && t.word_of_node_[i] < static_cast<int>(t.word_weight_.size());
    }
  }
  if (!ok) ThrowInputError(source, 0, "inconsistent vocabulary tree structure");
  return t;
}

void VocabularyTree::Save(const std::string& path) const {
  WriteBinaryArtifact(path, kVocabularyMagic, kVocabularyVersion, Serialize());
}

VocabularyTree VocabularyTree::Load(const std::string& path) {
  return Parse(ReadBinaryArtifact(path, kVocabularyMagic, kVocabularyVersion), path);
}

std::string VocabularyTree::Hash() const { return HashHex(Serialize()); }

}  // namespace vismap::loop
