// The presets of `vismap synth` (tiny, icg, bicocca): building, texture zones, path, camera
// rig, rates and error models, all in one SynthConfig that world.json records in full.
#pragma once

#include <string>
#include <vector>

#include "datasets/synth/floorplan.h"
#include "datasets/synth/texture.h"
#include "datasets/synth/trajectory.h"
#include "pipeline/core/config.h"

namespace vismap::synth {

struct StyleZone {
  Rect area;
  WallStyle style;
};

struct SynthConfig {
  std::string preset;
  uint64_t seed = 1;
  // Camera rig and images.
  double rate_hz = 15.0;
  double baseline_m = 0.18;
  double left_y_m = 0.09;     // the left camera's y in the robot frame
  double camera_height_m = 0.745;
  int width = 640, height = 480;
  double noise_sigma = 1.5;   // grey levels
  bool motion_blur = true;
  double exposure_s = 0.008;  // for motion blur
  bool exposure_change = true;
  double exposure_amplitude = 0.08;  // relative gain change
  int max_frames = 0;         // 0 = the whole path
  int dropped_frames = 0;     // frames missing in both cameras
  int dropped_right = 0;      // frames missing only in the right camera
  // Building.
  std::vector<Rect> free_space;
  std::vector<StyleZone> zones;  // first match wins; default rich
  double wall_height_m = 2.8;
  double wall_texel_m = 0.005, floor_texel_m = 0.02, ceiling_texel_m = 0.03;
  double cell_m = 0.1;
  // Motion and odometry.
  MotionOptions motion;
  OdometryErrorModel odometry;
  double odometry_noise_scale = 1.0;
  int64_t t0_us = 1300000000000000;  // Unix time of the first frame [us]

  Json ToJson() const;
  WallStyle StyleAt(double x, double y) const;
};

// InputError for an unknown preset name.
SynthConfig PresetConfig(const std::string& name);
std::vector<std::string> PresetNames();

}  // namespace vismap::synth
