// Online loop closing and map reuse in the tracker (issue 9 part 4, thesis §6.8, docs/loops.md
// "Online loop closing and map reuse") end to end on the `tiny` synthetic preset driven twice
// (`vismap synth --preset tiny --laps 2`, the first 400 frames: lap 1 and half of lap 2, to keep the
// test short): surf_ptam_loops.json as shipped (loops.online on)
// against the same variant with loops.online off. With map reuse the second lap is tracked on
// the first lap's points, so it adds far fewer points and no duplicates of old ones; the track
// stage writes loop_candidates/ as the offline loops stage does; the same bytes twice.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "datasets/dataset.h"
#include "datasets/synth/synth.h"
#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/text_table.h"
#include "pipeline/stages/loops_stage.h"
#include "pipeline/stages/track_outputs.h"
#include "pipeline/stages/track_stage.h"
#include "pipeline/stages/variant.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

const synth::SynthSummary& TwoLaps() {
  static const synth::SynthSummary data = [] {
    synth::SynthConfig config = synth::PresetConfig("tiny");
    config.motion.laps = 2;
    config.max_frames = 400;
    return synth::WriteSynthDataset(config, testing::ScratchDir("tiny_two_laps"));
  }();
  return data;
}

struct LapRun {
  std::string dir;
  Json counts;
  int points = 0;
  int lap2_points = 0;      // points made by keyframes of the second lap
  int lap2_duplicates = 0;  // of those, copies of a first-lap point (see Duplicates)
};

// A second-lap point that duplicates a first-lap one: within 0.10 m of it in the map and with a
// SURF descriptor as close as the duplicate merge accepts (0.35, full_ba.merge). The map is the
// corrected one with loops online; without, tiny's drift at the loop is ~0.03 m (docs/loops.md),
// so its duplicates lie within the radius too.
int Duplicates(const frontend::Map& map, int first_lap2_frame) {
  std::vector<const frontend::MapPoint*> lap1, lap2;
  for (const auto& [id, p] : map.points()) {
    if (p.synthetic || p.descriptor.empty()) continue;
    (map.keyframe(p.source_keyframe).frame_index < first_lap2_frame ? lap1 : lap2).push_back(&p);
  }
  int duplicates = 0;
  for (const frontend::MapPoint* b : lap2) {
    for (const frontend::MapPoint* a : lap1) {
      if ((a->position_in_world - b->position_in_world).norm() > 0.10) continue;
      double d2 = 0.0;
      for (size_t i = 0; i < a->descriptor.size(); ++i)
        d2 += std::pow(a->descriptor[i] - b->descriptor[i], 2);
      if (std::sqrt(d2) < 0.35) {
        ++duplicates;
        break;
      }
    }
  }
  return duplicates;
}

// The first frame of lap 2: after frame 100, the one whose true camera centre is nearest to
// frame 0's (the laps repeat one path, so it is frame 0's place again: frame 257 of tiny).
int FirstLap2Frame(const StereoDataset& dataset) {
  TrajectoryReadOptions tum;
  tum.format = "tum";
  const Trajectory truth = ReadTrajectory(dataset.extra_files().at("camera_poses_tum"), tum);
  size_t best = 100;
  for (size_t i = 100; i < truth.samples.size(); ++i) {
    if ((truth.samples[i].position - truth.samples[0].position).norm() <
        (truth.samples[best].position - truth.samples[0].position).norm())
      best = i;
  }
  EXPECT_LT((truth.samples[best].position - truth.samples[0].position).norm(), 0.05);
  return dataset.frames()[best].index;
}

LapRun Track(bool online, const std::string& name) {
  const synth::SynthSummary& data = TwoLaps();
  TrackStageInputs in;
  in.dataset_descriptor = data.descriptor_path;
  in.variant = LoadVariant(std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam_loops.json");
  EXPECT_TRUE(in.variant.loops.online.enabled);  // as shipped
  in.variant.loops.online.enabled = online;
  in.run_dir = testing::ScratchDir(name);
  LapRun out;
  out.dir = in.run_dir;
  out.counts = RunTrackStage(in).counts;
  const std::unique_ptr<StereoDataset> dataset = OpenDataset(data.descriptor_path);
  const int first_lap2_frame = FirstLap2Frame(*dataset);
  const frontend::Map map = ReadMapBinary(in.run_dir + "/local_ba/map.bin");
  out.points = static_cast<int>(map.points().size());
  for (const auto& [id, p] : map.points())
    out.lap2_points += map.keyframe(p.source_keyframe).frame_index >= first_lap2_frame;
  out.lap2_duplicates = Duplicates(map, first_lap2_frame);
  std::printf("%s: lap 2 from frame %d; %d points, %d made in lap 2, %d of them duplicates; counts %s\n",
              name.c_str(), first_lap2_frame, out.points, out.lap2_points, out.lap2_duplicates,
              out.counts.dump().c_str());
  return out;
}

TEST(MapReuseTiny, SecondLapReusesTheFirstLapsPoints) {
  const LapRun off = Track(false, "online_off");
  const LapRun on = Track(true, "online_on");
  EXPECT_FALSE(off.counts.contains("loops_closed"));
  EXPECT_FALSE(std::filesystem::exists(off.dir + "/loop_candidates"));
  EXPECT_GE(on.counts["loops_closed"].get<int>(), 1);
  EXPECT_GT(on.counts["map_reuse_frames"].get<int>(), 0);
  // Points made in lap 2 (frames 257-399), measured (seed 1): 225 with map reuse (the loop's
  // keyframe only), 3,920 without (10 keyframes): 5.7 %. The bound 25 % leaves 4x that. The
  // whole two laps (538 frames, docs/loops.md): 15,372 vs 25,025 map points (-38.6 %).
  EXPECT_LT(on.lap2_points, 0.25 * off.lap2_points);
  EXPECT_LT(on.points, off.points);
  // Second-lap copies of first-lap points: map reuse matches the old points instead. Measured:
  // 33 vs 152 (22 %; the 33 are corners of the loop's keyframe its SURF re-observation missed).
  // Bound: half (from frame 253, two lap-1 keyframes more in both runs, it was 68 vs 178, 38 %).
  EXPECT_LT(on.lap2_duplicates, 0.5 * off.lap2_duplicates);

  // loop_candidates/ written by the track stage, as the loops stage writes it.
  const Json candidates = ReadJsonFile(on.dir + "/loop_candidates/manifest.json");
  EXPECT_EQ(candidates["counts"]["accepted_loops"].get<int>(), on.counts["loops_closed"].get<int>());
  EXPECT_EQ(candidates["counts"]["false_accepted"].get<int>(), 0);
  EXPECT_EQ(candidates["extra"]["source"].get<std::string>(), "online, in the track stage (loops.online)");
  for (const char* file :
       {"candidates.csv", "loops.json", "nn_matrix.png", "ground_truth.json", "vocabulary.bin"})
    EXPECT_TRUE(std::filesystem::exists(on.dir + "/loop_candidates/" + file)) << file;

  // Deterministic: the same bytes again.
  const LapRun again = Track(true, "online_again");
  EXPECT_EQ(ReadTextFile(again.dir + "/local_ba/map.bin"), ReadTextFile(on.dir + "/local_ba/map.bin"));
  EXPECT_EQ(ReadTextFile(again.dir + "/local_ba/trajectory_frames.tum"),
            ReadTextFile(on.dir + "/local_ba/trajectory_frames.tum"));
  EXPECT_EQ(ReadTextFile(again.dir + "/loop_candidates/candidates.csv"),
            ReadTextFile(on.dir + "/loop_candidates/candidates.csv"));

  // The offline loops stage reruns on the result (its configuration differs from the online
  // record's, so it is not skipped; it replaces loop_candidates/) and finds the loop again.
  LoopsStageInputs loops;
  loops.run_dir = on.dir;
  loops.options =
      LoadVariant(std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam_loops.json").loops;
  const LoopsStageResult offline = RunLoopsStage(loops);
  EXPECT_FALSE(offline.skipped);
  EXPECT_GE(offline.counts["accepted_loops"].get<int>(), 1);
  EXPECT_EQ(offline.counts["false_accepted"].get<int>(), 0);
}

}  // namespace
}  // namespace vismap
