// `vismap synth`: builds the world of a preset, drives the robot through it, renders the
// stereo pair and writes everything in the Rawseeds layout (datasets/README.md, "Synthetic").
#pragma once

#include <memory>
#include <string>

#include "datasets/dataset.h"
#include "datasets/synth/presets.h"
#include "datasets/synth/renderer.h"
#include "datasets/synth/trajectory.h"

namespace vismap::synth {

// Built from a config: the textured world, the path, and the calibrated rig.
struct Scene {
  SynthConfig config;
  std::unique_ptr<World> world;
  std::unique_ptr<Trajectory> trajectory;
  StereoCalibration calibration;
};
Scene BuildScene(const SynthConfig& config);

// The left camera at relative time t [s]: world_from_robot(t) * robot_from_left.
Rigid3d WorldFromLeft(const Scene& scene, double t);

// Frame k of the timeline: time since the first frame [us], and how it is rendered.
int64_t FrameTimeUs(const SynthConfig& config, int k);
RenderOptions FrameRenderOptions(const Scene& scene, int k, bool right_camera);

struct SynthSummary {
  int frames = 0;              // rendered stereo frames
  double render_seconds = 0;   // rendering only
  double write_seconds = 0;    // PNG and text output
  double total_seconds = 0;
  int64_t bytes = 0;           // on disk
  double path_length_m = 0;
  std::string descriptor_path;
};

// Writes the dataset to out_dir (atomically: a partial folder is removed on error).
SynthSummary WriteSynthDataset(const SynthConfig& config, const std::string& out_dir);

// The prefix of the written session, e.g. "Synth_tiny_s1".
std::string SessionPrefix(const SynthConfig& config);

}  // namespace vismap::synth
