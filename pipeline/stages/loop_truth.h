// Ground truth for the `loops` stage: the true left-camera centre and viewing direction of
// every keyframe, from the dataset of the run — the synthetic presets' true camera poses
// ("camera_poses_tum", TUM, z = viewing direction) when the descriptor names them, else the
// dataset's ground truth (robot poses: planar ones give the heading as the viewing direction,
// 3-D ones the body z axis), linearly interpolated at the keyframe's timestamp (keyframes
// more than 0.5 s outside the ground truth's time span stay unknown). Robot-pose ground truth
// is used as is: the camera's fixed offset on the robot moves two poses of nearly the same
// heading by nearly the same amount.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>

#include "datasets/dataset.h"
#include "pipeline/frontend/map.h"

namespace vismap {

struct KeyframeTruth {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit
};

// Empty (and *source = "") when the dataset has no ground truth.
std::map<frontend::KeyframeId, KeyframeTruth> TrueKeyframePoses(const StereoDataset& dataset,
                                                                const frontend::Map& map,
                                                                std::string* source);

// True revisit: centres within max_distance_m and directions within max_angle_deg.
bool IsTrueRevisit(const KeyframeTruth& a, const KeyframeTruth& b, double max_distance_m,
                   double max_angle_deg);

}  // namespace vismap
