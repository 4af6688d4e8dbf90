// The whole chain (synth -> features -> track -> eval) on the first 80 frames of the `tiny`
// synthetic preset, with SURF PTAM: the CI guard of the front-end's accuracy.
#include <gtest/gtest.h>

#include "datasets/synth/synth.h"
#include "pipeline/core/artifact.h"
#include "pipeline/stages/run_stage.h"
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
  const Manifest track = ReadManifest(in.out_dir + "/local_ba", "local_ba", 1);
  EXPECT_EQ(track.counts.at("frames"), 80);
  EXPECT_EQ(track.counts.at("lost_frames"), 0);
  EXPECT_GT(m["matched"].get<int>(), 40);
  // Measured (seed 1): mean ATE 4.7 mm, std 2.9 mm, length 4.965 m vs 4.956 m (ratio 1.0019),
  // after SE(2) with the plane fit. Bounds: 15 mm (3x the mean; a 1 % scale error alone would
  // reach ~12 mm over 5 m) and the length within 1 % (5x the measured 0.19 %).
  EXPECT_LT(m["ate"]["mean"].get<double>(), 0.015);
  EXPECT_NEAR(m["length"]["ratio"].get<double>(), 1.0, 0.01);
}

}  // namespace
}  // namespace vismap
