// The Rawseeds session layout (RAWSEEDS.md): SVS_L/ and SVS_R/ with <CAM>_<sec>.<usec>.png,
// optional <prefix>-LISTS/, <prefix>-ODOMETRY_XYT.csv[.bz2], the ground-truth files, and the
// calibration in the descriptor. The synthetic generator writes exactly this layout.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "datasets/dataset_base.h"
#include "datasets/descriptor.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/text_table.h"

namespace vismap::datasets {
namespace fs = std::filesystem;

namespace {

struct TimedImage {
  double timestamp = 0.0;
  std::string path;
  std::string source;  // where it was listed, for messages
  int line = 0;
};

// "<CAM>_<sec>.<usec><ext>" -> seconds; false when the name does not match.
bool ParseImageName(const std::string& name, const std::string& camera, const std::string& ext,
                    double* timestamp) {
  const std::string head = camera + "_";
  if (name.size() <= head.size() + ext.size() || name.compare(0, head.size(), head) != 0 ||
      name.compare(name.size() - ext.size(), ext.size(), ext) != 0)
    return false;
  const std::string stamp = name.substr(head.size(), name.size() - head.size() - ext.size());
  const size_t dot = stamp.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == stamp.size()) return false;
  for (size_t i = 0; i < stamp.size(); ++i)
    if (i != dot && !std::isdigit(static_cast<unsigned char>(stamp[i]))) return false;
  const std::string usec = stamp.substr(dot + 1);
  // strtod, not std::stod: 400 digits overflow a double, and std::stod throws
  // std::out_of_range for them (docs/fuzzing.md); such a name is not a timestamp.
  *timestamp = std::strtod(stamp.substr(0, dot).c_str(), nullptr) +
               std::strtod(usec.c_str(), nullptr) / std::pow(10.0, static_cast<double>(usec.size()));
  return std::isfinite(*timestamp);
}

void CheckIncreasing(const std::vector<TimedImage>& images) {
  for (size_t i = 1; i < images.size(); ++i) {
    if (images[i].timestamp == images[i - 1].timestamp)
      ThrowInputError(images[i].source, images[i].line, "duplicate timestamp " + images[i].path);
    if (images[i].timestamp < images[i - 1].timestamp)
      ThrowInputError(images[i].source, images[i].line, "timestamps not sorted at " + images[i].path);
  }
}

std::string ExistingVariant(const std::string& base) {
  std::error_code ec;
  if (fs::exists(base, ec)) return base;
  if (fs::exists(base + ".bz2", ec)) return base + ".bz2";
  return "";
}

// The images of one camera, from the -LISTS files or from the folder.
std::vector<TimedImage> ListCamera(const std::string& root, const std::string& prefix,
                                   const std::string& camera, const std::string& dir, const std::string& ext,
                                   const std::string& mode) {
  std::error_code ec;
  const std::string folder = root + "/" + dir;
  if (!fs::is_directory(folder, ec)) ThrowInputError(folder, 0, "camera folder missing");
  const std::string lists = root + "/" + prefix + "-LISTS/" + prefix + "-" + camera;
  const std::string lst = ExistingVariant(lists + ".lst");
  const std::string csv = ExistingVariant(lists + ".csv");
  std::vector<TimedImage> images;
  if (mode == "lists" && lst.empty() && csv.empty())
    ThrowInputError(lists + ".lst", 0, "image list missing (image_list is \"lists\")");
  if (mode != "folder" && !lst.empty()) {
    std::istringstream in(ReadTextFile(lst));
    std::string line;
    int line_number = 0;
    while (std::getline(in, line)) {
      ++line_number;
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      if (line.empty()) continue;
      const std::string name = fs::path(line).filename().string();
      TimedImage image;
      if (!ParseImageName(name, camera, ext, &image.timestamp))
        ThrowInputError(lst, line_number,
                        "not a " + camera + "_<sec>.<usec>" + ext + " name: '" + line + "'");
      image.path = folder + "/" + name;
      image.source = lst;
      image.line = line_number;
      images.push_back(image);
    }
  } else if (mode != "folder" && !csv.empty()) {
    TextTableOptions options;
    options.columns = {1};
    const TextTable table = ReadTextTable(csv, options);
    for (size_t r = 0; r < table.rows.size(); ++r) {
      TimedImage image;
      image.timestamp = table.rows[r][0];
      char name[128];
      std::snprintf(name, sizeof(name), "%s_%.6f%s", camera.c_str(), image.timestamp, ext.c_str());
      image.path = folder + "/" + name;
      image.source = csv;
      image.line = table.line_numbers[r];
      images.push_back(image);
    }
  } else {
    for (const auto& entry : fs::directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      TimedImage image;
      if (!ParseImageName(name, camera, ext, &image.timestamp)) continue;
      image.path = entry.path().string();
      image.source = image.path;
      images.push_back(image);
    }
    std::sort(images.begin(), images.end(),
              [](const TimedImage& a, const TimedImage& b) { return a.timestamp < b.timestamp; });
  }
  if (images.empty()) ThrowInputError(folder, 0, "no " + camera + "_<sec>.<usec>" + ext + " images");
  CheckIncreasing(images);
  return images;
}

std::vector<OdometrySample> ReadOdometry(const std::string& path, bool mirror_y) {
  TextTableOptions options;
  options.columns = {7};
  const TextTable table = ReadTextTable(path, options);
  std::vector<OdometrySample> samples;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    if (r > 0 && !(row[0] > samples.back().timestamp))
      ThrowInputError(path, table.line_numbers[r],
                      row[0] == samples.back().timestamp ? "duplicate timestamp" : "timestamps not sorted");
    OdometrySample s;
    s.timestamp = row[0];
    s.x = row[4];
    s.y = mirror_y ? -row[5] : row[5];
    s.theta = mirror_y ? -row[6] : row[6];
    samples.push_back(s);
  }
  return samples;
}

// Checks a rawseeds-format ground truth: t, x, y, theta [, 9 covariance], finite and increasing.
void CheckGroundTruth(const std::string& path) {
  TextTableOptions options;
  options.columns = {4, 13};
  const TextTable table = ReadTextTable(path, options);
  for (size_t r = 1; r < table.rows.size(); ++r) {
    if (!(table.rows[r][0] > table.rows[r - 1][0]))
      ThrowInputError(
          path, table.line_numbers[r],
          table.rows[r][0] == table.rows[r - 1][0] ? "duplicate timestamp" : "timestamps not sorted");
  }
}

}  // namespace

std::unique_ptr<StereoDataset> OpenRawseeds(const Json& descriptor_json, JsonFields* fields,
                                            const std::string& descriptor_path, const std::string& segment) {
  auto dataset = std::make_unique<LoadedDataset>();
  dataset->descriptor_path_ = descriptor_path;
  std::string root, prefix, comment, left_camera = "SVS_L", right_camera = "SVS_R";
  std::string left_dir, right_dir, ext = ".png", image_list = "auto";
  double tolerance = 0.005;
  CommonOptions common;
  fields->Read("name", &dataset->name_);
  fields->Read("comment", &comment);
  if (!fields->Has("root")) fields->Fail("root", "missing (required): the session folder");
  fields->Read("root", &root);
  if (!fields->Has("prefix")) fields->Fail("prefix", "missing (required): e.g. \"Bicocca_2009-02-25b\"");
  fields->Read("prefix", &prefix);
  fields->Read("left_camera", &left_camera);
  fields->Read("right_camera", &right_camera);
  left_dir = left_camera;
  right_dir = right_camera;
  fields->Read("left_dir", &left_dir);
  fields->Read("right_dir", &right_dir);
  fields->Read("image_ext", &ext);
  fields->ReadChoice("image_list", {"auto", "lists", "folder"}, &image_list);
  fields->Read("pair_tolerance_s", &tolerance);
  if (!(tolerance >= 0)) fields->Fail("pair_tolerance_s", "must be >= 0");
  fields->Read("verify_images", &common.verify_images);
  fields->Read("skip_unreadable", &common.skip_unreadable);
  root = ResolvePath(root, descriptor_path, "root");
  std::error_code ec;
  if (!fs::is_directory(root, ec))
    ThrowInputError(root, 0, "session folder missing (descriptor " + descriptor_path + ")");

  if (!fields->Has("calibration"))
    fields->Fail("calibration", "missing (required): the Bouguet stereo calibration");
  dataset->calibration_ = ReadBouguetCalibration(fields->Object("calibration"));

  // Pair left and right by timestamp within the tolerance; count the unpaired.
  const std::vector<TimedImage> left = ListCamera(root, prefix, left_camera, left_dir, ext, image_list);
  const std::vector<TimedImage> right = ListCamera(root, prefix, right_camera, right_dir, ext, image_list);
  DatasetReport& report = dataset->report_;
  report.left_images = static_cast<int>(left.size());
  report.right_images = static_cast<int>(right.size());
  std::vector<StereoFrameInfo> all;
  size_t i = 0, j = 0;
  while (i < left.size() && j < right.size()) {
    const double dt = left[i].timestamp - right[j].timestamp;
    if (std::abs(dt) <= tolerance) {
      StereoFrameInfo frame;
      frame.index = static_cast<int>(all.size());
      frame.timestamp = left[i].timestamp;
      frame.left_path = left[i].path;
      frame.right_path = right[j].path;
      all.push_back(frame);
      ++i;
      ++j;
    } else if (dt < 0) {
      ++report.unpaired_left;
      ++i;
    } else {
      ++report.unpaired_right;
      ++j;
    }
  }
  report.unpaired_left += static_cast<int>(left.size() - i);
  report.unpaired_right += static_cast<int>(right.size() - j);
  report.paired = static_cast<int>(all.size());
  if (all.empty())
    ThrowInputError(
        root, 0,
        "no left and right images pair within pair_tolerance_s = " + std::to_string(tolerance) + " s");
  if (report.unpaired_left + report.unpaired_right > 0) {
    LogInfo(root + ": " + std::to_string(report.unpaired_left) + " left and " +
            std::to_string(report.unpaired_right) + " right images have no partner within " +
            std::to_string(tolerance) + " s");
  }

  // Odometry: "auto" = <prefix>-ODOMETRY_XYT.csv[.bz2] when present; "" = none.
  {
    JsonFields odometry = fields->Object("odometry");
    std::string path = "auto";
    bool mirror_y = false;
    odometry.Read("path", &path);
    odometry.Read("mirror_y", &mirror_y);
    odometry.Finish();
    if (path == "auto")
      path = ExistingVariant(root + "/" + prefix + "-ODOMETRY_XYT.csv");
    else if (!path.empty())
      path = ResolvePath(path, descriptor_path, "odometry.path");
    if (!path.empty()) dataset->odometry_ = ReadOdometry(path, mirror_y);
  }
  // Ground truth: "auto" = -GT-extended (whole run), else -GROUNDTRUTH.
  {
    JsonFields gt = fields->Object("ground_truth");
    std::string path = "auto", format = "rawseeds";
    gt.Read("path", &path);
    gt.ReadChoice("format", {"rawseeds", "tum"}, &format);
    if (gt.Has("robot_from_gt")) dataset->robot_from_ground_truth_ = ReadRigid(gt.Object("robot_from_gt"));
    gt.Finish();
    if (path == "auto") {
      path = ExistingVariant(root + "/" + prefix + "-GT-extended.csv");
      if (path.empty()) path = ExistingVariant(root + "/" + prefix + "-GROUNDTRUTH.csv");
    } else if (!path.empty()) {
      path = ResolvePath(path, descriptor_path, "ground_truth.path");
      if (!fs::exists(path, ec))
        ThrowInputError(path, 0, "ground truth file missing (descriptor " + descriptor_path + ")");
    }
    if (!path.empty()) {
      if (format == "rawseeds") CheckGroundTruth(path);
      dataset->ground_truth_path_ = path;
      dataset->ground_truth_format_ = format;
    }
  }
  {
    fields->Object("extra_files");
    if (descriptor_json.contains("extra_files")) {
      for (const auto& [key, value] : descriptor_json.at("extra_files").items()) {
        if (!value.is_string())
          throw InputError(descriptor_path + ": key 'extra_files." + key + "': expected a string");
        dataset->extra_files_[key] =
            ResolvePath(value.get<std::string>(), descriptor_path, "extra_files." + key);
      }
    }
  }

  dataset->frames_ = ApplySelection(all, ReadSegments(descriptor_json, fields, segment, &dataset->segment_));
  VerifyImages(common, dataset.get());
  return dataset;
}

}  // namespace vismap::datasets
