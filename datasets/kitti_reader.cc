// KITTI odometry layout: image_0/ (left) and image_1/ (right) with NNNNNN.png, calib.txt
// with the rectified projections P0 and P1, times.txt when present (else a rate), and
// poses.txt (row-major 3x4 world_from_left per frame) as ground truth.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "datasets/dataset_base.h"
#include "datasets/descriptor.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/text_table.h"

namespace vismap::datasets {
namespace fs = std::filesystem;

namespace {

// calib.txt lines "P0: 12 numbers"; returns name -> 3x4.
std::map<std::string, Eigen::Matrix<double, 3, 4>> ReadKittiCalib(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, 0, "cannot open the calibration file");
  std::map<std::string, Eigen::Matrix<double, 3, 4>> matrices;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const size_t colon = line.find(':');
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (colon == std::string::npos) ThrowInputError(path, line_number, "expected 'NAME: numbers'");
    const std::string name = line.substr(0, colon);
    std::istringstream values(line.substr(colon + 1));
    std::vector<double> v;
    double x;
    while (values >> x) v.push_back(x);
    if (!values.eof()) ThrowInputError(path, line_number, "not a number in " + name);
    if (v.size() != 12) continue;  // e.g. a 3x3 R_rect; only 3x4 matrices are used
    for (double e : v)
      if (!std::isfinite(e)) ThrowInputError(path, line_number, name + " is not finite");
    Eigen::Matrix<double, 3, 4> m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = v[4 * r + c];
    matrices[name] = m;
  }
  return matrices;
}

std::vector<std::string> PngNames(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) ThrowInputError(dir, 0, "image folder missing");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".png") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  if (names.empty()) ThrowInputError(dir, 0, "no .png images");
  return names;
}

}  // namespace

std::unique_ptr<StereoDataset> OpenKitti(const Json& descriptor_json, JsonFields* fields,
                                         const std::string& descriptor_path, const std::string& segment) {
  auto dataset = std::make_unique<LoadedDataset>();
  dataset->descriptor_path_ = descriptor_path;
  std::string root, times = "auto", ground_truth = "auto", comment;
  double rate_hz = 10.0;
  CommonOptions common;
  fields->Read("name", &dataset->name_);
  fields->Read("comment", &comment);
  if (!fields->Has("root")) fields->Fail("root", "missing (required): the sequence folder");
  fields->Read("root", &root);
  fields->Read("times", &times);
  fields->Read("rate_hz", &rate_hz);
  fields->Read("ground_truth", &ground_truth);
  fields->Read("verify_images", &common.verify_images);
  fields->Read("skip_unreadable", &common.skip_unreadable);
  if (!(rate_hz > 0)) fields->Fail("rate_hz", "must be positive");
  root = ResolvePath(root, descriptor_path, "root");
  std::error_code ec;
  if (!fs::is_directory(root, ec))
    ThrowInputError(root, 0, "sequence folder missing (descriptor " + descriptor_path + ")");

  // Calibration: rectified pinholes; baseline b = -P1(0,3) / P1(0,0).
  const std::string calib_path = root + "/calib.txt";
  const auto matrices = ReadKittiCalib(calib_path);
  for (const char* need : {"P0", "P1"})
    if (!matrices.count(need)) ThrowInputError(calib_path, 0, std::string("missing ") + need);
  const auto& p0 = matrices.at("P0");
  const auto& p1 = matrices.at("P1");
  if (!(p0(0, 0) > 0) || !(p0(1, 1) > 0))
    ThrowInputError(calib_path, 0, "P0 has a non-positive focal length");
  const double baseline = -(p1(0, 3) - p0(0, 3)) / p1(0, 0);
  if (!(baseline > 0)) ThrowInputError(calib_path, 0, "P1 does not lie to the right of P0 (baseline <= 0)");

  const std::vector<std::string> left_names = PngNames(root + "/image_0");
  const std::vector<std::string> right_names = PngNames(root + "/image_1");
  cv::Mat first = LoadGreyImage(root + "/image_0/" + left_names.front());
  StereoCalibration& calibration = dataset->calibration_;
  calibration.left.width = first.cols;
  calibration.left.height = first.rows;
  calibration.left.fx = p0(0, 0);
  calibration.left.fy = p0(1, 1);
  calibration.left.cx = p0(0, 2);
  calibration.left.cy = p0(1, 2);
  calibration.right = calibration.left;
  calibration.right.cx = p1(0, 2);
  calibration.right.cy = p1(1, 2);
  calibration.right_from_left = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-baseline, 0, 0));
  calibration.robot_from_left = Rigid3d(RobotFromOpticalRotation(), Eigen::Vector3d::Zero());
  if (fields->Has("robot_from_left"))
    calibration.robot_from_left = ReadRigid(fields->Object("robot_from_left"));
  calibration.rectified = true;

  // Pair by file name; count the unmatched.
  std::vector<StereoFrameInfo> all;
  DatasetReport& report = dataset->report_;
  report.left_images = static_cast<int>(left_names.size());
  report.right_images = static_cast<int>(right_names.size());
  std::vector<std::string> paired_names;
  size_t j = 0;
  for (const std::string& name : left_names) {
    while (j < right_names.size() && right_names[j] < name) {
      ++report.unpaired_right;
      ++j;
    }
    if (j < right_names.size() && right_names[j] == name) {
      paired_names.push_back(name);
      ++j;
    } else {
      ++report.unpaired_left;
    }
  }
  report.unpaired_right += static_cast<int>(right_names.size() - j);
  report.paired = static_cast<int>(paired_names.size());

  // Times: times.txt (one per image_0 frame, by the frame number in the name) or index / rate.
  std::vector<double> frame_times;
  const std::string times_path = times == "auto" ? root + "/times.txt"
                                 : times.empty() ? ""
                                                 : ResolvePath(times, descriptor_path, "times");
  const bool have_times = !times_path.empty() && (times != "auto" || fs::exists(times_path, ec));
  if (have_times) {
    TextTableOptions options;
    options.columns = {1};
    options.allow_header = false;
    const TextTable table = ReadTextTable(times_path, options);
    for (size_t r = 0; r < table.rows.size(); ++r) {
      frame_times.push_back(table.rows[r][0]);
      if (r > 0 && !(frame_times[r] > frame_times[r - 1]))
        ThrowInputError(times_path, table.line_numbers[r], "timestamps not strictly increasing");
    }
    dataset->ground_truth_times_path_ = times_path;
  } else {
    dataset->ground_truth_rate_hz_ = rate_hz;
  }
  for (const std::string& name : paired_names) {
    const std::string stem = name.substr(0, name.size() - 4);
    char* end = nullptr;
    const long number = std::strtol(stem.c_str(), &end, 10);
    if (end == stem.c_str() || *end != '\0' || number < 0)
      ThrowInputError(root + "/image_0/" + name, 0, "image name is not a frame number");
    StereoFrameInfo frame;
    if (have_times) {
      if (number >= static_cast<long>(frame_times.size()))
        ThrowInputError(times_path, 0,
                        "has " + std::to_string(frame_times.size()) + " lines, frame " + name + " has none");
      frame.timestamp = frame_times[number];
    } else {
      frame.timestamp = static_cast<double>(number) / rate_hz;
    }
    frame.left_path = root + "/image_0/" + name;
    frame.right_path = root + "/image_1/" + name;
    frame.index = static_cast<int>(all.size());
    all.push_back(frame);
  }

  // Ground truth: one pose per frame of the sequence.
  const std::string gt_path = ground_truth == "auto" ? root + "/poses.txt"
                              : ground_truth.empty()
                                  ? ""
                                  : ResolvePath(ground_truth, descriptor_path, "ground_truth");
  if (!gt_path.empty() && (ground_truth != "auto" || fs::exists(gt_path, ec))) {
    TextTableOptions options;
    options.columns = {12};
    options.allow_header = false;
    const TextTable poses = ReadTextTable(gt_path, options);
    if (poses.rows.size() < all.size())
      ThrowInputError(gt_path, 0,
                      "has " + std::to_string(poses.rows.size()) + " poses for " +
                          std::to_string(all.size()) + " frames");
    dataset->ground_truth_path_ = gt_path;
    dataset->ground_truth_format_ = "kitti";
  }
  dataset->ground_truth_of_robot_ = false;  // KITTI's poses are of the left camera (cam0)

  dataset->frames_ = ApplySelection(all, ReadSegments(descriptor_json, fields, segment, &dataset->segment_));
  VerifyImages(common, dataset.get());
  return dataset;
}

}  // namespace vismap::datasets
