// The one interface every dataset reader hands to the pipeline (issue 3 implements it for
// Rawseeds — real and synthetic — and KITTI). Stages open a dataset from its descriptor JSON
// and never look at the layout on disk.
#pragma once

#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pipeline/core/camera.h"
#include "pipeline/core/geometry.h"

namespace vismap {

struct StereoCalibration {
  PinholeCamera left;  // with the dataset's distortion (the pipeline undistorts)
  PinholeCamera right;
  Rigid3d right_from_left;  // stereo extrinsic: point_in_right = right_from_left * point_in_left
  Rigid3d robot_from_left;  // left optical frame in the robot frame (x forward, y left, z up)
  bool rectified = false;   // true when images are already rectified and undistorted (KITTI)
};

struct StereoFrameInfo {
  int index = 0;           // position in the selected sequence, 0-based
  double timestamp = 0.0;  // seconds
  std::string left_path;
  std::string right_path;
};

// Wheel odometry sample: the robot's planar pose in the odometry frame.
struct OdometrySample {
  double timestamp = 0.0;
  double x = 0.0, y = 0.0, theta = 0.0;
};

// Counts of what the reader dropped or could not pair, reported in the features manifest.
struct DatasetReport {
  int left_images = 0;
  int right_images = 0;
  int paired = 0;
  int unpaired_left = 0;
  int unpaired_right = 0;
  int skipped = 0;  // frames skipped by an explicit option (never silently)
};

class StereoDataset {
 public:
  virtual ~StereoDataset() = default;
  virtual const std::string& name() const = 0;
  virtual const std::string& descriptor_path() const = 0;
  virtual const StereoCalibration& calibration() const = 0;
  virtual const std::vector<StereoFrameInfo>& frames() const = 0;
  // Loads frame i as 8-bit greyscale; InputError naming the file when unreadable, truncated,
  // or when left and right differ in size.
  virtual void LoadFrame(int i, cv::Mat* left, cv::Mat* right) const = 0;
  // One image of frame i (0 left, 1 right), with the same checks against the calibrated size;
  // the base version loads the pair. The tracker needs the right image at keyframes only.
  virtual void LoadImage(int i, int side, cv::Mat* image) const {
    cv::Mat pair[2];
    LoadFrame(i, &pair[0], &pair[1]);
    *image = pair[side];
  }
  // Empty when the dataset has no odometry.
  virtual const std::vector<OdometrySample>& odometry() const = 0;
  // Ground truth file and its evaluator format ("rawseeds", "tum", "kitti", ...); empty if none.
  virtual std::string ground_truth_path() const = 0;
  virtual std::string ground_truth_format() const = 0;
  virtual const DatasetReport& report() const = 0;

  // KITTI-style ground truth has no timestamps: a times file, or else a rate (EvalOptions
  // gt_times_path / gt_rate_hz). Empty / 0 for formats that carry their own times.
  virtual std::string ground_truth_times_path() const { return ""; }
  virtual double ground_truth_rate_hz() const { return 0.0; }
  // The point of the robot the ground truth describes, in the robot frame (RAWSEEDS.md [U]:
  // not stated for Bicocca; descriptor key ground_truth.robot_from_gt, default identity).
  virtual const Rigid3d& robot_from_ground_truth() const = 0;
  // True when the ground truth describes the robot (Rawseeds, the synthetic presets): the
  // evaluation then moves the left camera's estimate to that point through
  // calibration().robot_from_left. False when it describes the left camera (KITTI).
  virtual bool ground_truth_of_robot() const = 0;
  // The selected segment's name ("" = all frames).
  virtual const std::string& segment() const = 0;
  // Further files the descriptor names ("extra_files": e.g. the synthetic world's
  // "camera_poses_tum" (6-D TUM ground truth of the left camera), "floorplan", "world"),
  // resolved to paths.
  virtual const std::map<std::string, std::string>& extra_files() const = 0;
};

// Opens the dataset a descriptor JSON names; InputError on any problem. `segment` selects a
// named entry of the descriptor's "segments" (overriding its "segment" key); "" = the default.
std::unique_ptr<StereoDataset> OpenDataset(const std::string& descriptor_path,
                                           const std::string& segment = "");

// The odometry pose of the left camera: odom_from_robot(x, y, theta) * robot_from_left.
Rigid3d OdomFromLeft(const OdometrySample& sample, const StereoCalibration& calibration);
// Linear interpolation (theta along the shorter arc) at time t; clamps outside the samples.
// VISMAP_CHECK: `odometry` not empty.
OdometrySample InterpolateOdometry(const std::vector<OdometrySample>& odometry, double t);

}  // namespace vismap
