// What the track stage needs to run the odometry fusion on a dataset: decide whether it runs
// (the variant enables it and the dataset has odometry overlapping the images; otherwise
// vision only, said in the log and the manifest), build the tracker hook, and afterwards
// report what it did and write the odometry-only baseline and the odometry factors.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "datasets/dataset.h"
#include "pipeline/core/config.h"
#include "pipeline/fusion/odometry_fusion.h"

namespace vismap::fusion {

struct FusionRun {
  std::unique_ptr<OdometryFusion> hook;  // null: vision only
  std::string mode;                      // "odometry fusion" or "vision only (<why>)"
  OdometryTrack track;                   // the dataset's odometry (empty when it has none)
  int covered_frames = 0;                // image times the odometry covers
};

// InputError (`source`) when the odometry does not overlap the first `num_frames` images.
FusionRun PrepareFusion(const FusionOptions& options, const StereoDataset& dataset, int num_frames,
                        const std::string& source);

// {"mode", "odometry_samples", "covered_frames", and the hook's summary counts}.
Json FusionReport(const FusionRun& run);

// Odometry alone: the left camera's pose at the image times it covers, in the tracker's world
// (the left camera of the first covered image), as (time, world_from_left): the baseline of
// "what vision adds". Empty when there is no odometry.
std::vector<std::pair<double, Rigid3d>> OdometryPoses(const OdometryTrack& track,
                                                      const std::vector<double>& image_times);

// The odometry factors: a, b (keyframe ids as the tracker numbered them; map.bin re-numbers
// densely, so join on a_frame, b_frame: the keyframes' dataset frame indices), a_from_b
// (qx qy qz qw tx ty tz), the 36 entries of sqrt_information row by row; for the full-loop BA.
std::string OdometryFactorsCsv(const std::vector<frontend::RelativePoseFactor>& factors,
                               const frontend::Map& map);

// Reads that file back against `map` (a map.bin of the same run): each factor's keyframes found
// by a_frame / b_frame and given `map`'s ids. InputError (path, line) on a wrong header, a row
// that is not 47 finite numbers, a rotation that is not a unit quaternion, or a frame index
// that is no keyframe of `map`.
std::vector<frontend::RelativePoseFactor> ReadOdometryFactorsCsv(const std::string& path,
                                                                 const frontend::Map& map);

}  // namespace vismap::fusion
