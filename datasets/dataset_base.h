// The plain-data implementation of StereoDataset that every reader fills in, and the reader
// entry points OpenDataset dispatches to.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "datasets/dataset.h"
#include "pipeline/core/config.h"

namespace vismap::datasets {

class LoadedDataset : public StereoDataset {
 public:
  const std::string& name() const override { return name_; }
  const std::string& descriptor_path() const override { return descriptor_path_; }
  const StereoCalibration& calibration() const override { return calibration_; }
  const std::vector<StereoFrameInfo>& frames() const override { return frames_; }
  void LoadFrame(int i, cv::Mat* left, cv::Mat* right) const override;
  void LoadImage(int i, int side, cv::Mat* image) const override;
  const std::vector<OdometrySample>& odometry() const override { return odometry_; }
  std::string ground_truth_path() const override { return ground_truth_path_; }
  std::string ground_truth_format() const override { return ground_truth_format_; }
  const DatasetReport& report() const override { return report_; }
  std::string ground_truth_times_path() const override { return ground_truth_times_path_; }
  double ground_truth_rate_hz() const override { return ground_truth_rate_hz_; }
  const Rigid3d& robot_from_ground_truth() const override { return robot_from_ground_truth_; }
  bool ground_truth_of_robot() const override { return ground_truth_of_robot_; }
  const std::string& segment() const override { return segment_; }
  const std::map<std::string, std::string>& extra_files() const override { return extra_files_; }

  std::string name_, descriptor_path_;
  StereoCalibration calibration_;
  std::vector<StereoFrameInfo> frames_;
  std::vector<OdometrySample> odometry_;
  std::string ground_truth_path_, ground_truth_format_, ground_truth_times_path_;
  double ground_truth_rate_hz_ = 0.0;
  Rigid3d robot_from_ground_truth_;
  bool ground_truth_of_robot_ = true;
  std::string segment_;
  DatasetReport report_;
  std::map<std::string, std::string> extra_files_;
};

// Options every reader shares, read from the top level of the descriptor.
struct CommonOptions {
  bool verify_images = false;    // open and size-check every selected image at open time
  bool skip_unreadable = false;  // with verify_images: drop unreadable pairs (counted) instead of failing
};

// Opens every selected pair when options.verify_images; drops (and counts) or throws.
void VerifyImages(const CommonOptions& options, LoadedDataset* dataset);

std::unique_ptr<StereoDataset> OpenKitti(const Json& descriptor_json, JsonFields* fields,
                                         const std::string& descriptor_path, const std::string& segment);
std::unique_ptr<StereoDataset> OpenRawseeds(const Json& descriptor_json, JsonFields* fields,
                                            const std::string& descriptor_path, const std::string& segment);

}  // namespace vismap::datasets
