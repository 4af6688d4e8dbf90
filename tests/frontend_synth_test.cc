// The whole chain (synth -> features -> track -> eval) on the first 80 frames of the `tiny`
// synthetic preset, with SURF PTAM: the CI guard of the front-end's accuracy.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "datasets/synth/synth.h"
#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/stages/run_stage.h"
#include "pipeline/stages/track_outputs.h"
#include "pipeline/stages/track_stage.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

TEST(FrontendSynth, TinyPresetEndToEnd) {
  synth::SynthConfig config = synth::PresetConfig("tiny");
  config.max_frames = 80;  // ~5 m; keeps render + features + track near 30 s on 2 busy cores
  const std::string data = testing::ScratchDir("frontend_synth_data");
  const synth::SynthSummary written = synth::WriteSynthDataset(config, data);
  RunInputs in;
  in.dataset_descriptor = written.descriptor_path;
  in.variant_path = std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json";
  in.out_dir = testing::ScratchDir("frontend_synth_run");
  const Json m = RunPipeline(in);
  const Manifest track = ReadManifest(in.out_dir + "/local_ba", "local_ba", kLocalBaFormatVersion);
  EXPECT_EQ(track.counts.at("frames"), 80);
  EXPECT_EQ(track.counts.at("lost_frames"), 0);
  EXPECT_GT(m["matched"].get<int>(), 40);
  // Measured (seed 1): mean ATE 3.3 mm, std 2.0 mm, length 4.956 m vs 4.956 m (ratio 1.000),
  // after SE(2) with the plane fit (4.7 mm and 1.0019 before the appearance update). Bounds:
  // 15 mm (3x the larger mean; a 1 % scale error alone would reach ~12 mm over 5 m) and the
  // length within 1 % (5x the larger 0.19 %).
  EXPECT_LT(m["ate"]["mean"].get<double>(), 0.015);
  EXPECT_NEAR(m["length"]["ratio"].get<double>(), 1.0, 0.01);

  // keyframes.bin: every keyframe of map.bin (same ids and frames, in order), at its pose as
  // tracked (trajectory_keyframes.tum, printed to 1e-9 m), and only that: no descriptors.
  const std::string kf_path = in.out_dir + "/keyframes/keyframes.bin";
  const std::vector<TrackedKeyframe> tracked = ReadKeyframesBinary(kf_path);
  const frontend::Map map = ReadMapBinary(in.out_dir + "/local_ba/map.bin");
  TrajectoryReadOptions tum_format;
  tum_format.format = "tum";
  const Trajectory tum = ReadTrajectory(in.out_dir + "/keyframes/trajectory_keyframes.tum", tum_format);
  ASSERT_EQ(tracked.size(), static_cast<size_t>(track.counts.at("keyframes")));
  ASSERT_EQ(tracked.size(), map.keyframes().size());
  ASSERT_EQ(tracked.size(), tum.samples.size());
  size_t i = 0;
  for (const auto& [id, kf] : map.keyframes()) {
    EXPECT_EQ(tracked[i].id, id.value);
    EXPECT_EQ(tracked[i].frame_index, kf.frame_index);
    EXPECT_EQ(tracked[i].timestamp, kf.timestamp);
    EXPECT_NEAR(tracked[i].timestamp, tum.samples[i].t, 1e-6);
    EXPECT_LT((tracked[i].world_from_left.translation - tum.samples[i].position).norm(), 1e-6);
    EXPECT_LT(tracked[i].world_from_left.rotation.angularDistance(tum.samples[i].rotation), 1e-6);
    ++i;
  }
  EXPECT_LT(std::filesystem::file_size(kf_path), 100 * tracked.size());  // 76 bytes a keyframe
}

// The first two corners of `tiny` at 5 Hz instead of 7.5: 0.83 rad/s is 9.5 degrees a frame
// (110 px at f = 669, the icg preset's 8.8 at 7.5 Hz), more than the decaying velocity
// follows where a turn starts and stops.
// The coarse fallback (last pose / wider window) and the navigation rotation rule of the
// SURF PTAM variant carry the run through; without them the same frames are lost.
TEST(FrontendSynth, TightTurnsAtFiveHertz) {
  synth::SynthConfig config = synth::PresetConfig("tiny");
  config.rate_hz = 5.0;
  config.max_frames = 100;  // ~9.5 m, both corners of the first long side
  const std::string data = testing::ScratchDir("frontend_turn_data");
  const synth::SynthSummary written = synth::WriteSynthDataset(config, data);
  const std::string variant_path = std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json";
  Json variant = Json::parse(std::ifstream(variant_path));
  ASSERT_GT(variant["track"]["patch_tracking"]["coarse_fallback_radius_px"].get<double>(), 0.0);
  ASSERT_GT(variant["track"]["keyframes"]["navigation_rotation_deg"].get<double>(), 0.0);

  RunInputs in;
  in.dataset_descriptor = written.descriptor_path;
  in.variant_path = variant_path;
  in.out_dir = testing::ScratchDir("frontend_turn_run");
  const Json m = RunPipeline(in);
  const Manifest track = ReadManifest(in.out_dir + "/local_ba", "local_ba", kLocalBaFormatVersion);
  EXPECT_EQ(track.counts.at("frames"), 100);
  EXPECT_EQ(track.counts.at("reinitializations"), 0);
  // Measured (seed 1): 0 lost frames, mean ATE 0.040 m, length 9.38 vs 9.55 m (ratio 0.982);
  // without the two additions 8 lost frames, 2 re-initializations and 0.24 m. Bounds: 2 lost
  // frames, 3.5x the mean ATE, twice the length error.
  EXPECT_LE(track.counts.at("lost_frames"), 2);
  EXPECT_LT(m["ate"]["mean"].get<double>(), 0.14);
  EXPECT_NEAR(m["length"]["ratio"].get<double>(), 1.0, 0.04);

  // The thesis's rules alone (no fallback, keyframes by distance in navigation).
  variant["track"]["patch_tracking"]["coarse_fallback_radius_px"] = 0.0;
  variant["track"]["keyframes"]["navigation_rotation_deg"] = 0.0;
  const std::string plain_path = testing::ScratchDir("frontend_turn_variant") + "/plain.json";
  std::ofstream(plain_path) << variant.dump(2);
  in.variant_path = plain_path;
  in.out_dir = testing::ScratchDir("frontend_turn_run_plain");
  RunPipeline(in);
  const Manifest plain = ReadManifest(in.out_dir + "/local_ba", "local_ba", kLocalBaFormatVersion);
  EXPECT_GT(plain.counts.at("lost_frames") + plain.counts.at("reinitializations"),
            track.counts.at("lost_frames") + track.counts.at("reinitializations"));
}

}  // namespace
}  // namespace vismap
