// Shared pieces of the dataset descriptor JSON (datasets/README.md documents the schema):
// where paths point, the calibration block, and the frame selection (segments).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "datasets/dataset.h"
#include "pipeline/core/config.h"
#include "pipeline/core/rigid_json.h"  // ReadRigid / WriteRigid

namespace vismap::datasets {

// The real-data root that "${VISMAP_DATA}" in a descriptor path stands for: $VISMAP_DATA when
// set, else the first "<ancestor>/shared/datasets" above the descriptor's folder (so a
// checkout beside ../shared/datasets works without setting anything); empty when neither.
std::string DataRoot(const std::string& descriptor_path);

// Resolves a descriptor path: "${VISMAP_DATA}/..." against DataRoot(), an absolute path as
// is, anything else relative to the folder holding the descriptor.
std::string ResolvePath(const std::string& value, const std::string& descriptor_path, const std::string& key);

// A frame selection: a time window [t_start, t_end] in the dataset's seconds, or an inclusive
// 0-based frame range of the paired sequence (either or both).
struct FrameSelection {
  double t_start = -1e300;
  double t_end = 1e300;
  int first_frame = 0;
  int last_frame = -1;  // -1: to the end
  int step = 1;         // keep every step-th frame
  bool IsAll() const {
    return t_start <= -1e299 && t_end >= 1e299 && first_frame == 0 && last_frame < 0 && step == 1;
  }
};
FrameSelection ReadSelection(JsonFields fields);

// Reads "segments" (name -> selection) and "segment" (the default name, "" = all) and picks
// `override_segment` when it is not empty. InputError naming an unknown segment.
FrameSelection ReadSegments(const Json& descriptor_json, JsonFields* descriptor,
                            const std::string& override_segment, std::string* chosen_name);

// Applies a selection to the full paired sequence and renumbers the indices from 0.
std::vector<StereoFrameInfo> ApplySelection(const std::vector<StereoFrameInfo>& all,
                                            const FrameSelection& selection);

// "calibration": Bouguet stereo fields (fc_left, cc_left, kc_left, alpha_c_left, the same for
// _right, om, T with T_unit), image_size, robot_from_left, rectified. Missing fields are errors.
StereoCalibration ReadBouguetCalibration(JsonFields fields);
Json WriteBouguetCalibration(const StereoCalibration& calibration);

// The optical frame of a forward-looking camera in the robot frame (x forward, y left, z up):
// quaternion (x, y, z, w) = (0.5, -0.5, 0.5, -0.5) of RAWSEEDS.md.
Eigen::Matrix3d RobotFromOpticalRotation();

// Loads one image as 8-bit grey; InputError naming the file when unreadable or empty.
cv::Mat LoadGreyImage(const std::string& path);
// Loads both and checks they have the same size (and the calibrated size, if non-zero).
void LoadStereoPair(const StereoFrameInfo& frame, int expected_width, int expected_height, cv::Mat* left,
                    cv::Mat* right);

}  // namespace vismap::datasets
