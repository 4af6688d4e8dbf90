// Every parameter of the odometry fusion (thesis §5.5, §6.5), read from the "fusion" object of
// a variant file. Defaults live here; unknown keys are errors naming the key. A variant
// without a "fusion" object (or with "enabled": false) runs as vision only; so does a
// dataset without odometry (KITTI), which the track stage logs and writes into its manifest.
#pragma once

#include <cstdint>
#include <string>

#include "pipeline/core/config.h"

namespace vismap::fusion {

// The odometry error model behind the odometry factors' covariance: standard deviations that
// grow with the distance driven and the angle turned between two keyframes, with floors.
struct OdometryNoiseOptions {
  double translation_sigma_per_m = 0.01;   // [m per m driven]
  double rotation_sigma_per_m = 0.005;     // heading drift [rad per m driven]
  double rotation_sigma_per_rad = 0.01;    // [rad per rad turned]
  double min_translation_sigma_m = 0.002;  // floor (encoder ticks, timing)
  double min_rotation_sigma_rad = 0.001;   // floor
  // The robot's floor is not flat (ramps, thresholds): height, roll and pitch are not measured
  // by planar odometry and get this fixed standard deviation in the factor.
  double out_of_plane_sigma_m = 0.05;
  double out_of_plane_sigma_rad = 0.02;
};

struct SyntheticPointOptions {
  bool enabled = false;
  int max_points = 80;       // per weak keyframe (§6.5: "up to 80")
  int keyframes = 10;        // reprojected into the last n keyframes (§6.5: 10), the new one included
  double min_depth_m = 1.0;  // random depth in front of the keyframe's left camera
  double max_depth_m = 6.0;
  uint64_t seed = 1;  // explicit seed; each keyframe draws from seed + keyframe id
};

struct FusionOptions {
  bool enabled = false;
  // "velocity": the decaying-velocity model of §4.2.1; "odometry": the last pose shifted by the
  // odometry between the two image times.
  std::string prediction = "odometry";
  // Fallback (§5.5): a frame with fewer visual inliers than this takes the last pose shifted by
  // odometry (§6.5 counts keyframes "with less than 30 or no visual features"); keyframes are
  // then added after the tracker's navigation distance / rotation (track.keyframes). 0: off.
  int min_visual_inliers = 30;
  // A keyframe observing fewer real map points than this is weak (gets synthetic points).
  int weak_keyframe_points = 30;
  SyntheticPointOptions synthetic_points;
  // Relative-pose factors between consecutive keyframes in local BA (and for the full-loop BA).
  bool odometry_factors = false;
  OdometryNoiseOptions odometry_noise;

  // Reads the "fusion" object; InputError naming the key on a bad or unknown one.
  void FromJson(const Json& fusion, const std::string& source);
  Json ToJson() const;
  bool Check(std::string* error) const;
};

}  // namespace vismap::fusion
