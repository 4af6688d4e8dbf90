#include "pipeline/loop/vocabulary_tree.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "pipeline/core/errors.h"
#include "pipeline/loop/keyframe_database.h"

namespace vismap::loop {
namespace {

constexpr int kDims = 64;

std::string TempPath(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/vocabulary_tree_test";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

std::vector<float> RandomUnitRows(int n, std::mt19937* rng) {
  std::normal_distribution<float> g(0.f, 1.f);
  std::vector<float> rows(static_cast<size_t>(n) * kDims);
  for (int i = 0; i < n; ++i) {
    float norm = 0.f;
    for (int j = 0; j < kDims; ++j) {
      rows[i * kDims + j] = g(*rng);
      norm += rows[i * kDims + j] * rows[i * kDims + j];
    }
    for (int j = 0; j < kDims; ++j) rows[i * kDims + j] /= std::sqrt(norm);
  }
  return rows;
}

// Per-dimension descriptor noise of a view: two views of a point then lie ~0.23 apart, as matched
// SURF descriptors do (the tracker's re-observation accepts up to 0.35).
constexpr float kNoise = 0.02f;

// A view of a place: its descriptors with noise (as SURF under a small viewpoint change),
// 20 % of them replaced by random ones (occlusion, new structure).
std::vector<float> View(const std::vector<float>& place, float noise, std::mt19937* rng) {
  std::normal_distribution<float> g(0.f, noise);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> view = place;
  const int n = static_cast<int>(place.size() / kDims);
  const std::vector<float> clutter = RandomUnitRows(n, rng);
  for (int i = 0; i < n; ++i) {
    const bool replace = u(*rng) < 0.2f;
    for (int j = 0; j < kDims; ++j) {
      view[i * kDims + j] = replace ? clutter[i * kDims + j] : view[i * kDims + j] + g(*rng);
    }
  }
  return view;
}

struct World {
  std::vector<std::vector<float>> places;
  std::vector<TrainingDocument> training;
};

// 60 places of 300 descriptors; the tree is trained on other views of 40 of them plus 20
// unrelated images, so it has not seen the exact descriptors it is queried with.
World MakeWorld(uint32_t seed) {
  std::mt19937 rng(seed);
  World w;
  for (int p = 0; p < 60; ++p) w.places.push_back(RandomUnitRows(300, &rng));
  for (int p = 0; p < 40; ++p) w.training.push_back({View(w.places[p], kNoise, &rng)});
  for (int p = 0; p < 20; ++p) w.training.push_back({RandomUnitRows(300, &rng)});
  return w;
}

VocabularyOptions SmallTree() {
  VocabularyOptions o;
  o.branching = 8;
  o.depth = 3;
  return o;
}

TEST(VocabularyTree, FindsTheRightPlaceAmongDistractors) {
  const World w = MakeWorld(3);
  const VocabularyTree tree = VocabularyTree::Train(w.training, kDims, SmallTree());
  EXPECT_GT(tree.num_words(), 200);  // 8^3 = 512 at most
  KeyframeDatabase db(&tree);
  std::mt19937 rng(11);
  for (int p = 0; p < 60; ++p) {
    const std::vector<float> view = View(w.places[p], kNoise, &rng);
    db.Add(p, tree.Transform(view.data(), 300));
  }
  int first = 0;
  for (int p = 0; p < 60; ++p) {
    const std::vector<float> query = View(w.places[p], kNoise, &rng);
    const std::vector<DatabaseHit> hits = db.Query(tree.Transform(query.data(), 300), 3);
    ASSERT_EQ(hits.size(), 3u);
    first += hits[0].id == p;
    EXPECT_GE(hits[0].score, hits[1].score);
    // The score through the inverted files equals the direct L1 score.
    EXPECT_NEAR(hits[0].score, Score(tree.Transform(query.data(), 300).bow, db.words(hits[0].id).bow), 1e-12);
  }
  // Every place, including the 20 the tree was not trained on, is found first.
  EXPECT_EQ(first, 60);
}

TEST(VocabularyTree, ScoreIsOneForTheSameImageAndZeroForDisjointWords) {
  const World w = MakeWorld(5);
  const VocabularyTree tree = VocabularyTree::Train(w.training, kDims, SmallTree());
  const ImageWords a = tree.Transform(w.places[0].data(), 300);
  EXPECT_NEAR(Score(a.bow, a.bow), 1.0, 1e-12);
  BowVector x = {{1, 0.5}, {2, 0.5}}, y = {{3, 1.0}};
  EXPECT_EQ(Score(x, y), 0.0);
  BowVector z = {{1, 0.25}, {3, 0.75}};
  EXPECT_NEAR(Score(x, z), 1.0 - (0.25 + 0.5 + 0.75) / 2.0, 1e-12);
}

TEST(VocabularyTree, DirectIndexNodeIsTheAncestorAtItsLevel) {
  const World w = MakeWorld(6);
  VocabularyOptions o = SmallTree();
  o.direct_index_level = 1;
  const VocabularyTree tree = VocabularyTree::Train(w.training, kDims, o);
  const ImageWords a = tree.Transform(w.places[1].data(), 300);
  std::set<int> nodes(a.direct_node.begin(), a.direct_node.end());
  EXPECT_LE(nodes.size(), 8u);  // level 1 has at most k nodes
  EXPECT_GE(nodes.size(), 4u);
  for (int n : nodes) EXPECT_GE(n, 1);
}

TEST(VocabularyTree, SameSeedSameTreeForAnyThreadCountOtherSeedOtherTree) {
  const World w = MakeWorld(7);
  VocabularyOptions o = SmallTree();
  const std::string one = VocabularyTree::Train(w.training, kDims, o).Hash();
  EXPECT_EQ(one, VocabularyTree::Train(w.training, kDims, o).Hash());
  o.threads = 2;
  EXPECT_EQ(one, VocabularyTree::Train(w.training, kDims, o).Hash()) << "thread count changed the tree";
  o.threads = 1;
  o.seed = 2;
  EXPECT_NE(one, VocabularyTree::Train(w.training, kDims, o).Hash());
}

TEST(VocabularyTree, SaveLoadRoundTripGivesIdenticalQueries) {
  const World w = MakeWorld(8);
  const VocabularyTree tree = VocabularyTree::Train(w.training, kDims, SmallTree());
  const std::string path = TempPath("vocab.bin");
  tree.Save(path);
  const VocabularyTree back = VocabularyTree::Load(path);
  EXPECT_EQ(back.Hash(), tree.Hash());
  EXPECT_EQ(back.num_words(), tree.num_words());
  KeyframeDatabase db_a(&tree), db_b(&back);
  for (int p = 0; p < 30; ++p) {
    db_a.Add(p, tree.Transform(w.places[p].data(), 300));
    db_b.Add(p, back.Transform(w.places[p].data(), 300));
  }
  for (int p = 30; p < 40; ++p) {
    const std::vector<DatabaseHit> a = db_a.Query(tree.Transform(w.places[p].data(), 300), 5);
    const std::vector<DatabaseHit> b = db_b.Query(back.Transform(w.places[p].data(), 300), 5);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].id, b[i].id);
      EXPECT_EQ(a[i].score, b[i].score);
    }
  }
}

std::string OneLineError(const std::string& path) {
  try {
    VocabularyTree::Load(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(VocabularyTree, MissingOrCorruptFileIsOneLineNamingIt) {
  const World w = MakeWorld(9);
  const std::string path = TempPath("corrupt.bin");
  VocabularyTree::Train(w.training, kDims, SmallTree()).Save(path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes[bytes.size() / 2] ^= 0x5a;
  {
    std::ofstream out(path, std::ios::binary);
    out << bytes;
  }
  const std::string corrupt = OneLineError(path);
  EXPECT_NE(corrupt.find(path), std::string::npos) << corrupt;
  EXPECT_NE(corrupt.find("checksum"), std::string::npos) << corrupt;
  EXPECT_EQ(corrupt.find('\n'), std::string::npos);
  const std::string missing = OneLineError(TempPath("nope.bin"));
  EXPECT_NE(missing.find("nope.bin"), std::string::npos) << missing;
  EXPECT_EQ(missing.find('\n'), std::string::npos);
  {
    std::ofstream out(path, std::ios::binary);
    out << "VMFEATv1 not a vocabulary at all, just long enough";
  }
  EXPECT_NE(OneLineError(path).find("magic"), std::string::npos);
}

TEST(VocabularyOptions, ChecksValuesAndRejectsUnknownKeys) {
  VocabularyOptions o;
  std::string error;
  EXPECT_TRUE(o.Check(&error));
  o.direct_index_level = 5;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("direct_index_level"), std::string::npos);
  EXPECT_THROW(VocabularyOptions::FromJson(JsonFields(Json{{"brnaching", 3}}, "v.json")), InputError);
  const VocabularyOptions read =
      VocabularyOptions::FromJson(JsonFields(Json{{"branching", 6}, {"depth", 3}}, "v.json"));
  EXPECT_EQ(read.branching, 6);
  EXPECT_EQ(read.depth, 3);
}

}  // namespace
}  // namespace vismap::loop
