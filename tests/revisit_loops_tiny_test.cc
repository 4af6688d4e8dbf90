// Loops on every lap with map reuse (issue 9 "loops found on every lap", docs/loops.md "Revisit
// queries"): `tiny` driven three times (`vismap synth --preset tiny --laps 3`, the first 700
// frames: laps 1 and 2 and two thirds of lap 3), surf_ptam_loops.json as shipped against the same
// variant with the revisit queries off (map_reuse.revisit_query_distance_m 0, the variant before
// them). Map reuse makes almost no keyframes on laps 2 and 3, so without the revisit queries the
// tree is not asked there and lap 3 gets no loop; with them lap 3 gets one, none is false, the
// revisit keyframes add no map points, and the run gives the same bytes twice.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "datasets/dataset.h"
#include "datasets/synth/synth.h"
#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/text_table.h"
#include "pipeline/loop/loop_types.h"
#include "pipeline/stages/track_outputs.h"
#include "pipeline/stages/track_stage.h"
#include "pipeline/stages/variant.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

const synth::SynthSummary& ThreeLaps() {
  static const synth::SynthSummary data = [] {
    synth::SynthConfig config = synth::PresetConfig("tiny");
    config.motion.laps = 3;
    config.max_frames = 700;
    return synth::WriteSynthDataset(config, testing::ScratchDir("tiny_three_laps"));
  }();
  return data;
}

// The first frame of each lap after the first: a frame whose true camera centre is within 5 cm
// of frame 0's, the nearest of its run of such frames (the laps repeat one path; tiny's laps 2
// and 3 start at frames 257 and 513).
std::vector<int> LapStarts(const StereoDataset& dataset) {
  TrajectoryReadOptions tum;
  tum.format = "tum";
  const Trajectory truth = ReadTrajectory(dataset.extra_files().at("camera_poses_tum"), tum);
  auto distance = [&](size_t i) { return (truth.samples[i].position - truth.samples[0].position).norm(); };
  std::vector<int> starts;
  size_t i = 100;  // past the start's own neighbourhood
  while (i < truth.samples.size()) {
    if (distance(i) >= 0.05) {
      ++i;
      continue;
    }
    size_t best = i;
    for (; i < truth.samples.size() && distance(i) < 0.05; ++i) {
      if (distance(i) < distance(best)) best = i;
    }
    starts.push_back(dataset.frames()[best].index);
    i = best + 100;
  }
  return starts;
}

struct LapsRun {
  std::string dir;
  Json counts;
  int points = 0;
  std::vector<int> loops_by_lap = std::vector<int>(3, 0);  // accepted loops by the query's lap
  int true_accepted = 0, false_accepted = 0;
};

LapsRun Track(double revisit_query_distance_m, const std::string& name) {
  const synth::SynthSummary& data = ThreeLaps();
  TrackStageInputs in;
  in.dataset_descriptor = data.descriptor_path;
  in.variant = LoadVariant(std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam_loops.json");
  EXPECT_EQ(in.variant.loops.online.map_reuse.revisit_query_distance_m, 2.0);  // as shipped
  in.variant.loops.online.map_reuse.revisit_query_distance_m = revisit_query_distance_m;
  in.run_dir = testing::ScratchDir(name);
  LapsRun out;
  out.dir = in.run_dir;
  out.counts = RunTrackStage(in).counts;
  const std::unique_ptr<StereoDataset> dataset = OpenDataset(data.descriptor_path);
  const std::vector<int> starts = LapStarts(*dataset);
  EXPECT_EQ(starts.size(), 2u);  // laps 2 and 3 begin within the 700 frames
  const frontend::Map map = ReadMapBinary(in.run_dir + "/local_ba/map.bin");
  out.points = static_cast<int>(map.points().size());
  for (const loop::AcceptedLoop& loop : loop::ReadLoopsFile(in.run_dir + "/loop_candidates/loops.json")) {
    const int frame = map.keyframe(loop.query).frame_index;
    int lap = 0;
    for (int start : starts) lap += frame >= start;
    ++out.loops_by_lap[lap];
  }
  const Json truth = ReadJsonFile(in.run_dir + "/loop_candidates/ground_truth.json");
  out.true_accepted = truth["true_accepted"].get<int>();
  out.false_accepted = truth["false_accepted"].get<int>();
  std::printf(
      "%s: laps from frames %d, %d; %d points; loops by lap %d / %d / %d (%d true, %d false); counts %s\n",
      name.c_str(), starts.size() > 0 ? starts[0] : -1, starts.size() > 1 ? starts[1] : -1, out.points,
      out.loops_by_lap[0], out.loops_by_lap[1], out.loops_by_lap[2], out.true_accepted, out.false_accepted,
      out.counts.dump().c_str());
  return out;
}

TEST(RevisitLoopsTiny, ALoopOnEveryLapWithMapReuse) {
  const LapsRun off = Track(0.0, "revisit_off");
  const LapsRun on = Track(2.0, "revisit_on");
  // Without revisit queries (measured, seed 1): one loop, at lap 2's first keyframe (frame 288),
  // and nothing on lap 3, whose frames all run on map reuse without making a keyframe.
  EXPECT_EQ(off.counts["revisit_keyframes"].get<int>(), 0);
  EXPECT_EQ(off.loops_by_lap[2], 0);
  // With them (measured): lap 2 frame 288 (its first keyframe, as without), lap 3 frame 622 (a
  // revisit query, against keyframe 19 = frame 109, 58 inliers); both true (ground truth: true
  // camera centres within 2.5 m, viewing directions within 45 degrees), 1 revisit keyframe. The
  // other revisit queries are held back by the 4 m separation (tiny's laps are 17 m of tight
  // curves) or find lap 1's keyframes "recent" (a tiny lap is 256 frames, under recent_frames).
  // A first version with a 60-frame separation closed 5 loops here (2 on lap 2, 3 on lap 3).
  EXPECT_EQ(on.loops_by_lap[0], 0);
  EXPECT_GE(on.loops_by_lap[1], 1);
  EXPECT_GE(on.loops_by_lap[2], 1);
  EXPECT_EQ(on.false_accepted, 0);
  EXPECT_EQ(on.true_accepted, on.loops_by_lap[1] + on.loops_by_lap[2]);
  EXPECT_GE(on.counts["revisit_keyframes"].get<int>(), 1);
  EXPECT_EQ(on.counts["loops_closed"].get<int>(), on.true_accepted);
  // The revisit keyframes only re-observe: map points within 1 % of the run without them
  // (measured: 15,372 in both runs, here and on all 793 frames; the revisit keyframes' local BAs
  // could drop a few outliers more or fewer, hence a margin instead of equality).
  EXPECT_LT(on.points, 1.01 * off.points);
  EXPECT_GT(on.points, 0.99 * off.points);

  // Deterministic, the revisit path included: the same bytes again.
  const LapsRun again = Track(2.0, "revisit_again");
  for (const char* file :
       {"/local_ba/map.bin", "/local_ba/trajectory_frames.tum", "/loop_candidates/candidates.csv"})
    EXPECT_EQ(ReadTextFile(again.dir + file), ReadTextFile(on.dir + file)) << file;
}

}  // namespace
}  // namespace vismap
