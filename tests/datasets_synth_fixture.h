// The short `tiny` dataset the synthetic-generator tests share: written once per test binary.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "datasets/dataset.h"
#include "datasets/synth/synth.h"
#include "pipeline/core/config.h"
#include "pipeline/core/text_table.h"
#include "tests/test_data.h"

namespace vismap::synth {

inline SynthConfig FixtureConfig() {
  SynthConfig config = PresetConfig("tiny");
  config.seed = 3;
  config.max_frames = 90;
  config.dropped_frames = 1;
  config.dropped_right = 1;
  return config;
}

// Written once for all tests of the binary.
struct Fixture {
  SynthConfig config = FixtureConfig();
  std::string dir;
  SynthSummary summary;
  std::unique_ptr<StereoDataset> dataset;
  Json world;
  Fixture() {
    dir = ::vismap::testing::ScratchDir("synth_fixture") + "/tiny";
    summary = WriteSynthDataset(config, dir);
    dataset = OpenDataset(dir + "/dataset.json");
    world = ReadJsonFile(dir + "/world.json");
  }
};
inline const Fixture& Written() {
  static const Fixture fixture;
  return fixture;
}

// TUM file -> world_from_left per line (timestamp order).
inline std::vector<std::pair<double, Rigid3d>> ReadTum(const std::string& path) {
  TextTableOptions options;
  options.columns = {8};
  const TextTable table = ReadTextTable(path, options);
  std::vector<std::pair<double, Rigid3d>> poses;
  for (const auto& r : table.rows)
    poses.push_back({r[0], Rigid3d(Eigen::Quaterniond(r[7], r[4], r[5], r[6]), Eigen::Vector3d(r[1], r[2], r[3]))});
  return poses;
}

}  // namespace vismap::synth
