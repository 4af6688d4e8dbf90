// OpenDataset: reads the descriptor's top level and hands it to the reader it names.
#include "datasets/dataset.h"

#include <cmath>

#include "datasets/dataset_base.h"
#include "datasets/descriptor.h"
#include "pipeline/core/errors.h"

namespace vismap {

std::unique_ptr<StereoDataset> OpenDataset(const std::string& descriptor_path, const std::string& segment) {
  const Json json = ReadJsonFile(descriptor_path);
  JsonFields fields(json, descriptor_path);
  if (!fields.Has("reader")) fields.Fail("reader", "missing (required): \"rawseeds\" or \"kitti\"");
  std::string reader;
  fields.ReadChoice("reader", {"rawseeds", "kitti"}, &reader);
  std::unique_ptr<StereoDataset> dataset =
      reader == "kitti" ? datasets::OpenKitti(json, &fields, descriptor_path, segment)
                        : datasets::OpenRawseeds(json, &fields, descriptor_path, segment);
  fields.Finish();
  return dataset;
}

Rigid3d OdomFromLeft(const OdometrySample& sample, const StereoCalibration& calibration) {
  const Eigen::Matrix3d odom_from_robot_rotation =
      Eigen::AngleAxisd(sample.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Rigid3d odom_from_robot(odom_from_robot_rotation, Eigen::Vector3d(sample.x, sample.y, 0.0));
  return odom_from_robot * calibration.robot_from_left;
}

OdometrySample InterpolateOdometry(const std::vector<OdometrySample>& odometry, double t) {
  VISMAP_CHECK(!odometry.empty(), "no odometry");
  if (t <= odometry.front().timestamp) return odometry.front();
  if (t >= odometry.back().timestamp) return odometry.back();
  size_t lo = 0, hi = odometry.size() - 1;
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    (odometry[mid].timestamp <= t ? lo : hi) = mid;
  }
  const OdometrySample& a = odometry[lo];
  const OdometrySample& b = odometry[hi];
  const double w = (t - a.timestamp) / (b.timestamp - a.timestamp);
  OdometrySample out;
  out.timestamp = t;
  out.x = a.x + w * (b.x - a.x);
  out.y = a.y + w * (b.y - a.y);
  out.theta = WrapAngle(a.theta + w * WrapAngle(b.theta - a.theta));
  return out;
}

namespace datasets {

void LoadedDataset::LoadFrame(int i, cv::Mat* left, cv::Mat* right) const {
  VISMAP_CHECK(i >= 0 && i < static_cast<int>(frames_.size()), "frame " << i << " out of range");
  LoadStereoPair(frames_[i], calibration_.left.width, calibration_.left.height, left, right);
}

void LoadedDataset::LoadImage(int i, int side, cv::Mat* image) const {
  VISMAP_CHECK(i >= 0 && i < static_cast<int>(frames_.size()), "frame " << i << " out of range");
  VISMAP_CHECK(side == 0 || side == 1, "side " << side);
  const std::string& path = side == 0 ? frames_[i].left_path : frames_[i].right_path;
  *image = LoadGreyImage(path);
  const int width = calibration_.left.width, height = calibration_.left.height;
  if (width > 0 && (image->cols != width || image->rows != height))
    ThrowInputError(path, 0,
                    "size " + std::to_string(image->cols) + "x" + std::to_string(image->rows) +
                        " differs from the calibrated " + std::to_string(width) + "x" + std::to_string(height));
}

void VerifyImages(const CommonOptions& options, LoadedDataset* dataset) {
  if (!options.verify_images) return;
  std::vector<StereoFrameInfo> kept;
  for (const StereoFrameInfo& frame : dataset->frames_) {
    cv::Mat left, right;
    try {
      LoadStereoPair(frame, dataset->calibration_.left.width, dataset->calibration_.left.height, &left,
                     &right);
    } catch (const InputError&) {
      if (!options.skip_unreadable) throw;
      ++dataset->report_.skipped;
      continue;
    }
    kept.push_back(frame);
    kept.back().index = static_cast<int>(kept.size()) - 1;
  }
  dataset->frames_ = kept;
}

}  // namespace datasets
}  // namespace vismap
