// Vocabulary tree speed (thesis §6.7: tree update + query 190 ms a keyframe; our target 5 ms):
// one keyframe's quantization (Transform), the query of the n = 8 best and the insert, with
// 1,000 keyframes already in the database. Generated descriptors: 1,000 keyframes of 800
// descriptors, each a noisy copy of a landmark of a 60,000-landmark world seen through a sliding
// window (consecutive keyframes share most landmarks, as along a path), so inverted files have
// realistic lengths. Tree k = 10, L = 4 (the variant's), trained on 200 keyframes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "pipeline/loop/keyframe_database.h"
#include "pipeline/loop/vocabulary_tree.h"

namespace {

constexpr int kDims = 64;
constexpr int kPerKeyframe = 800;
constexpr int kLandmarks = 60000;

struct World {
  std::vector<float> landmarks;
  std::mt19937 rng{7};

  World() : landmarks(static_cast<size_t>(kLandmarks) * kDims) {
    std::normal_distribution<float> g(0.f, 1.f);
    for (int i = 0; i < kLandmarks; ++i) Normalize(&landmarks[static_cast<size_t>(i) * kDims], g);
  }
  template <typename G>
  void Normalize(float* d, G& g) {
    float norm = 0.f;
    for (int j = 0; j < kDims; ++j) {
      d[j] = g(rng);
      norm += d[j] * d[j];
    }
    for (int j = 0; j < kDims; ++j) d[j] /= std::sqrt(norm);
  }
  // Keyframe k sees landmarks [60 k, 60 k + 800) (mod the world), with descriptor noise.
  std::vector<float> Keyframe(int k) {
    std::normal_distribution<float> noise(0.f, 0.03f);
    std::vector<float> d(static_cast<size_t>(kPerKeyframe) * kDims);
    for (int i = 0; i < kPerKeyframe; ++i) {
      const float* l = &landmarks[static_cast<size_t>((60 * k + i) % kLandmarks) * kDims];
      for (int j = 0; j < kDims; ++j) d[static_cast<size_t>(i) * kDims + j] = l[j] + noise(rng);
    }
    return d;
  }
};

void BM_VocabularyQueryAndInsert(benchmark::State& state) {
  World world;
  std::vector<vismap::loop::TrainingDocument> training;
  for (int k = 0; k < 200; ++k) training.push_back({world.Keyframe(5 * k)});
  vismap::loop::VocabularyOptions options;  // k = 10, L = 4
  const vismap::loop::VocabularyTree tree = vismap::loop::VocabularyTree::Train(training, kDims, options);
  vismap::loop::KeyframeDatabase db(&tree);
  const int in_database = static_cast<int>(state.range(0));
  for (int k = 0; k < in_database; ++k) {
    const std::vector<float> d = world.Keyframe(k);
    db.Add(k, tree.Transform(d.data(), kPerKeyframe));
  }
  // Queries revisit the first lap (landmarks already in the database).
  std::vector<std::vector<float>> queries;
  for (int q = 0; q < 64; ++q) queries.push_back(world.Keyframe(q * 7));
  int64_t next_id = in_database;
  size_t q = 0;
  double best_score = 0.0;
  for (auto _ : state) {
    const vismap::loop::ImageWords words = tree.Transform(queries[q % queries.size()].data(), kPerKeyframe);
    const std::vector<vismap::loop::DatabaseHit> hits = db.Query(words, 8);
    db.Add(next_id++, words);
    best_score += hits.empty() ? 0.0 : hits[0].score;
    ++q;
  }
  state.counters["words"] = tree.num_words();
  state.counters["database"] = in_database;
  state.counters["mean_best_score"] = best_score / std::max<size_t>(1, q);
}
// Iterations fixed so the database stays near its nominal size (1,000 -> 1,200).
BENCHMARK(BM_VocabularyQueryAndInsert)->Arg(1000)->Iterations(200)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
