// The loops stage over a generated two-lap loop written as a finished run (local_ba/map.bin +
// manifest): loops found, byte-identical outputs twice, skipped on a matching manifest, rerun
// with other options, ground-truth evaluation, and one-line errors for bad runs / vocabularies.
#include "pipeline/stages/loops_stage.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/loop/loop_test_scene.h"
#include "pipeline/stages/loops_report.h"
#include "pipeline/stages/track_outputs.h"
#include "pipeline/stages/track_stage.h"

namespace vismap {
namespace {

std::string MakeRun(const std::string& name, const frontend::Map& map) {
  const std::string run = ::testing::TempDir() + "/loops_stage_test/" + name;
  std::filesystem::remove_all(run);
  std::filesystem::create_directories(run + "/local_ba");
  WriteMapBinary(run + "/local_ba/map.bin", map);
  Manifest m;
  m.stage = "local_ba";
  m.format_version = kLocalBaFormatVersion;
  WriteManifest(run + "/local_ba", m);
  return run;
}

std::string Bytes(const std::string& path) { return ReadFileBytes(path); }

loop::LoopClosingOptions SmallTreeOptions() {
  loop::LoopClosingOptions o;
  o.enabled = true;
  o.tree.branching = 8;
  o.tree.depth = 3;
  return o;
}

const Rigid3d kDrift(So3Exp(Eigen::Vector3d(0, 0.04, 0)), Eigen::Vector3d(0.3, 0.0, 0.2));

TEST(LoopsStage, FindsTheLoopDeterministicallyAndResumes) {
  const loop::testing::LoopScene scene = loop::testing::MakeLoopScene(40, kDrift, 1);
  const std::string run = MakeRun("two_laps", scene.map);
  LoopsStageInputs in;
  in.run_dir = run;
  in.options = SmallTreeOptions();
  const LoopsStageResult first = RunLoopsStage(in);
  EXPECT_FALSE(first.skipped);
  EXPECT_GE(first.counts["accepted_loops"].get<int64_t>(), 1);
  EXPECT_EQ(first.counts["keyframes"].get<int64_t>(), 40);
  EXPECT_GT(first.counts["verified"].get<int64_t>(), first.counts["accepted_loops"].get<int64_t>());
  const std::string dir = run + "/loop_candidates";
  const std::vector<loop::AcceptedLoop> loops = loop::ReadLoopsFile(dir + "/loops.json");
  ASSERT_EQ(static_cast<int64_t>(loops.size()), first.counts["accepted_loops"].get<int64_t>());
  EXPECT_GE(loops[0].query.value, loop::testing::kKeyframesPerLap);
  const std::string csv = Bytes(dir + "/candidates.csv"), json = Bytes(dir + "/loops.json"),
                    png = Bytes(dir + "/nn_matrix.png");
  EXPECT_NE(csv.find("accepted"), std::string::npos);

  EXPECT_TRUE(RunLoopsStage(in).skipped);  // manifest matches
  in.force = true;
  EXPECT_FALSE(RunLoopsStage(in).skipped);
  EXPECT_EQ(Bytes(dir + "/candidates.csv"), csv);
  EXPECT_EQ(Bytes(dir + "/loops.json"), json);
  EXPECT_EQ(Bytes(dir + "/nn_matrix.png"), png);
  // Candidates verified on one thread and on three: the same bytes; the thread count is not
  // part of the manifest, so another count finds the stage up to date.
  for (int threads : {1, 3}) {
    in.threads = threads;
    EXPECT_FALSE(RunLoopsStage(in).skipped);
    EXPECT_EQ(Bytes(dir + "/candidates.csv"), csv) << threads;
    EXPECT_EQ(Bytes(dir + "/loops.json"), json) << threads;
  }
  in.force = false;
  in.threads = 2;
  EXPECT_TRUE(RunLoopsStage(in).skipped);
  in.threads = 0;

  // Other options: redone without --force; a K_B demand no revisit meets accepts nothing.
  in.force = false;
  in.options.detector.min_old_frames = 9;
  const LoopsStageResult strict = RunLoopsStage(in);
  EXPECT_FALSE(strict.skipped);
  EXPECT_EQ(strict.counts["accepted_loops"].get<int64_t>(), 0);

  // The trained tree written by the stage serves as a vocabulary file: same loops.
  const std::string vocab = ::testing::TempDir() + "/loops_stage_test/vocab.bin";
  in.options = SmallTreeOptions();
  in.force = true;
  RunLoopsStage(in);
  std::filesystem::copy_file(dir + "/vocabulary.bin", vocab,
                             std::filesystem::copy_options::overwrite_existing);
  in.vocabulary_file = vocab;
  RunLoopsStage(in);
  EXPECT_EQ(Bytes(dir + "/loops.json"), json);
  EXPECT_FALSE(std::filesystem::exists(dir + "/vocabulary.bin"));
}

TEST(LoopsStage, GroundTruthCountsTheLoopTrueAndNoneFalse) {
  const loop::testing::LoopScene scene = loop::testing::MakeLoopScene(45, kDrift, 2);
  const loop::LoopClosingOptions options = SmallTreeOptions();
  std::vector<loop::TrainingDocument> docs;
  for (const auto& [id, kf] : scene.map.keyframes()) docs.push_back({kf.features[0].descriptors});
  const loop::VocabularyTree tree = loop::VocabularyTree::Train(docs, 64, options.tree);
  loop::LoopDetector detector(&tree, options.detector);
  std::vector<loop::LoopQueryResult> results;
  for (const auto& [id, kf] : scene.map.keyframes()) results.push_back(detector.AddKeyframe(scene.map, id));
  KeyframeTruths truth;
  for (const auto& [id, kf] : scene.map.keyframes()) {
    const Rigid3d& pose = scene.true_world_from_left[id.value];
    truth[id] = {pose.translation, pose.rotation * Eigen::Vector3d::UnitZ()};
  }
  // The variant's thresholds: on this circle keyframes 3 places apart (36 degrees, 1.9 m) still
  // see a large part of the same wall, which SURF verification rightly accepts.
  const double o_d = options.true_max_distance_m, o_a = options.true_max_angle_deg;
  const Json j = EvaluateCandidates(scene.map, results, truth, options.detector, o_d, o_a);
  EXPECT_GE(j["true_accepted"].get<int64_t>(), 1);
  EXPECT_EQ(j["false_accepted"].get<int64_t>(), 0);
  EXPECT_EQ(j["precision"].get<double>(), 1.0);
  // Lap-2 keyframes 30..44 each have a true old keyframe (their place 30 keyframes back).
  EXPECT_EQ(j["revisit_queries"].get<int64_t>(), 15);
  EXPECT_GE(j["recall"].get<double>(), 0.8);
  // The same truth shifted by 10 m makes every accepted loop false: the test can fail.
  for (auto& [id, t] : truth) {
    if (id.value >= loop::testing::kKeyframesPerLap) t.centre.x() += 10.0;
  }
  const Json shifted = EvaluateCandidates(scene.map, results, truth, options.detector, o_d, o_a);
  EXPECT_EQ(shifted["true_accepted"].get<int64_t>(), 0);
  EXPECT_EQ(shifted["false_accepted"].get<int64_t>(), j["true_accepted"].get<int64_t>());
}

std::string ErrorOf(const LoopsStageInputs& in) {
  try {
    RunLoopsStage(in);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(LoopsStage, BadRunsAndVocabulariesAreOneLineNamingTheFile) {
  LoopsStageInputs in;
  in.options = SmallTreeOptions();
  in.run_dir = ::testing::TempDir() + "/loops_stage_test/no_such_run";
  std::string e = ErrorOf(in);
  EXPECT_NE(e.find("no_such_run/local_ba/manifest.json"), std::string::npos) << e;

  const std::string empty = MakeRun("empty", frontend::Map(frontend::testing::MakeRig()));
  in.run_dir = empty;
  e = ErrorOf(in);
  EXPECT_NE(e.find("map.bin"), std::string::npos) << e;
  EXPECT_NE(e.find("no keyframes"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(empty + "/loop_candidates"));

  const loop::testing::LoopScene scene = loop::testing::MakeLoopScene(5, Rigid3d(), 3);
  in.run_dir = MakeRun("short", scene.map);
  const std::string bad = ::testing::TempDir() + "/loops_stage_test/bad_vocab.bin";
  {
    std::ofstream out(bad, std::ios::binary);
    out << "not a vocabulary";
  }
  in.vocabulary_file = bad;
  e = ErrorOf(in);
  EXPECT_NE(e.find("bad_vocab.bin"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  in.vocabulary_file = ::testing::TempDir() + "/loops_stage_test/missing_vocab.bin";
  e = ErrorOf(in);
  EXPECT_NE(e.find("missing_vocab.bin"), std::string::npos) << e;
  EXPECT_FALSE(std::filesystem::exists(in.run_dir + "/loop_candidates"));

  // A map.bin whose keyframe holds fewer descriptor values than its keypoints need: the
  // vocabulary tree would read past them; one line naming the file and the keyframe instead.
  frontend::Map cut = scene.map;
  frontend::ImageFeatures& left = cut.mutable_keyframe(cut.keyframes().begin()->first).features[0];
  ASSERT_GT(left.descriptor_size, 0);
  ASSERT_GT(left.descriptors.size(), 0u);
  left.descriptors.resize(left.descriptors.size() - left.descriptor_size);
  in.vocabulary_file.clear();
  in.run_dir = MakeRun("cut_descriptors", cut);
  e = ErrorOf(in);
  EXPECT_NE(e.find("map.bin"), std::string::npos) << e;
  EXPECT_NE(e.find("descriptor values for"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(in.run_dir + "/loop_candidates"));
}

}  // namespace
}  // namespace vismap
