#include "datasets/descriptor.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "datasets/image_file.h"
#include "pipeline/core/errors.h"

namespace vismap::datasets {
namespace fs = std::filesystem;

namespace {
const char kDataPlaceholder[] = "${VISMAP_DATA}";

std::vector<double> RequireVector(JsonFields* fields, const char* key, size_t min_size, size_t max_size) {
  if (!fields->Has(key)) fields->Fail(key, "missing (required)");
  std::vector<double> v;
  fields->Read(key, &v);
  if (v.size() < min_size || v.size() > max_size) {
    fields->Fail(key, "expected " + std::to_string(min_size) +
                          (min_size == max_size ? "" : "-" + std::to_string(max_size)) + " numbers, got " +
                          std::to_string(v.size()));
  }
  for (double x : v)
    if (!std::isfinite(x)) fields->Fail(key, "must be finite");
  return v;
}

PinholeCamera ReadCamera(JsonFields* fields, const std::string& side, int width, int height) {
  PinholeCamera camera;
  camera.width = width;
  camera.height = height;
  const std::string fc = "fc_" + side, cc = "cc_" + side, kc = "kc_" + side, alpha = "alpha_c_" + side;
  const std::vector<double> f = RequireVector(fields, fc.c_str(), 2, 2);
  const std::vector<double> c = RequireVector(fields, cc.c_str(), 2, 2);
  const std::vector<double> k = RequireVector(fields, kc.c_str(), 4, 5);
  double skew = 0.0;
  fields->Read(alpha.c_str(), &skew);
  if (skew != 0.0) fields->Fail(alpha, "non-zero skew is not supported");
  camera.fx = f[0];
  camera.fy = f[1];
  camera.cx = c[0];
  camera.cy = c[1];
  for (size_t i = 0; i < k.size(); ++i) camera.kc[i] = k[i];
  std::string error;
  if (!camera.Check(&error)) fields->Fail(fc, error);
  return camera;
}
}  // namespace

std::string DataRoot(const std::string& descriptor_path) {
  if (const char* env = std::getenv("VISMAP_DATA"); env && *env) return env;
  std::error_code ec;
  fs::path dir = fs::absolute(fs::path(descriptor_path), ec).parent_path();
  while (!dir.empty()) {
    const fs::path candidate = dir / "shared" / "datasets";
    if (fs::is_directory(candidate, ec)) return candidate.string();
    if (dir == dir.root_path()) break;
    dir = dir.parent_path();
  }
  return "";
}

std::string ResolvePath(const std::string& value, const std::string& descriptor_path,
                        const std::string& key) {
  if (value.rfind(kDataPlaceholder, 0) == 0) {
    const std::string root = DataRoot(descriptor_path);
    if (root.empty()) {
      ThrowInputError(descriptor_path, 0,
                      "key '" + key +
                          "' uses ${VISMAP_DATA} but VISMAP_DATA is not set and no "
                          "shared/datasets folder lies above the descriptor");
    }
    return root + value.substr(sizeof(kDataPlaceholder) - 1);
  }
  if (!value.empty() && value[0] == '/') return value;
  const fs::path base = fs::path(descriptor_path).parent_path();
  return (base / value).lexically_normal().string();
}

FrameSelection ReadSelection(JsonFields fields) {
  FrameSelection s;
  std::string comment;
  fields.Read("t_start", &s.t_start);
  fields.Read("t_end", &s.t_end);
  fields.Read("first_frame", &s.first_frame);
  fields.Read("last_frame", &s.last_frame);
  fields.Read("step", &s.step);
  fields.Read("comment", &comment);
  fields.Finish();
  if (s.t_end < s.t_start) fields.Fail("t_end", "is before t_start");
  if (s.first_frame < 0) fields.Fail("first_frame", "must be >= 0");
  if (s.last_frame >= 0 && s.last_frame < s.first_frame) fields.Fail("last_frame", "is before first_frame");
  if (s.step < 1) fields.Fail("step", "must be >= 1");
  return s;
}

FrameSelection ReadSegments(const Json& descriptor_json, JsonFields* descriptor,
                            const std::string& override_segment, std::string* chosen_name) {
  std::string name;
  descriptor->Read("segment", &name);
  if (!override_segment.empty()) name = override_segment;
  descriptor->Object("segments");  // type-checks and marks the key as known
  std::map<std::string, FrameSelection> segments;
  if (descriptor_json.contains("segments")) {
    for (const auto& [key, value] : descriptor_json.at("segments").items()) {
      segments[key] = ReadSelection(JsonFields(value, descriptor->source(), "segments." + key));
    }
  }
  *chosen_name = name;
  if (name.empty() || name == "all") {
    chosen_name->clear();
    return FrameSelection();
  }
  auto it = segments.find(name);
  if (it == segments.end()) {
    std::string known;
    for (const auto& [key, value] : segments) known += (known.empty() ? "" : ", ") + key;
    throw InputError(descriptor->source() + ": segment '" + name + "' is not in \"segments\" (known: " +
                     (known.empty() ? "none" : known) + ", or \"all\")");
  }
  return it->second;
}

std::vector<StereoFrameInfo> ApplySelection(const std::vector<StereoFrameInfo>& all,
                                            const FrameSelection& selection) {
  std::vector<StereoFrameInfo> kept;
  int position = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    const StereoFrameInfo& f = all[i];
    const int index = static_cast<int>(i);
    if (index < selection.first_frame) continue;
    if (selection.last_frame >= 0 && index > selection.last_frame) break;
    if (f.timestamp < selection.t_start || f.timestamp > selection.t_end) continue;
    if (position++ % selection.step != 0) continue;
    StereoFrameInfo copy = f;
    copy.index = static_cast<int>(kept.size());
    kept.push_back(copy);
  }
  return kept;
}

Eigen::Matrix3d RobotFromOpticalRotation() {
  Eigen::Matrix3d r;
  r << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return r;
}

StereoCalibration ReadBouguetCalibration(JsonFields fields) {
  StereoCalibration calibration;
  std::vector<int> size;
  if (!fields.Has("image_size")) fields.Fail("image_size", "missing (required): [width, height]");
  fields.Read("image_size", &size);
  if (size.size() != 2 || size[0] <= 0 || size[1] <= 0)
    fields.Fail("image_size", "expected [width, height] > 0");
  calibration.left = ReadCamera(&fields, "left", size[0], size[1]);
  calibration.right = ReadCamera(&fields, "right", size[0], size[1]);
  const std::vector<double> om = RequireVector(&fields, "om", 3, 3);
  const std::vector<double> t = RequireVector(&fields, "T", 3, 3);
  std::string unit = "mm";
  fields.ReadChoice("T_unit", {"mm", "m"}, &unit);
  const double scale = unit == "mm" ? 1e-3 : 1.0;
  // Bouguet: X_right = R(om) X_left + T, i.e. right_from_left.
  calibration.right_from_left =
      Rigid3d(So3Exp(Eigen::Vector3d(om[0], om[1], om[2])), scale * Eigen::Vector3d(t[0], t[1], t[2]));
  if (fields.Has("robot_from_left")) {
    calibration.robot_from_left = ReadRigid(fields.Object("robot_from_left"));
  } else {
    fields.Fail("robot_from_left", "missing (required): the left optical frame in the robot frame");
  }
  fields.Read("rectified", &calibration.rectified);
  std::string comment;
  fields.Read("comment", &comment);
  fields.Finish();
  return calibration;
}

Json WriteBouguetCalibration(const StereoCalibration& c) {
  auto cam = [](const PinholeCamera& p, const std::string& side, Json* j) {
    (*j)["fc_" + side] = {p.fx, p.fy};
    (*j)["cc_" + side] = {p.cx, p.cy};
    (*j)["kc_" + side] = {p.kc[0], p.kc[1], p.kc[2], p.kc[3], p.kc[4]};
    (*j)["alpha_c_" + side] = 0.0;
  };
  Json j = Json::object();
  j["image_size"] = {c.left.width, c.left.height};
  cam(c.left, "left", &j);
  cam(c.right, "right", &j);
  const Eigen::Vector3d om = So3Log(c.right_from_left.rotation.toRotationMatrix());
  const Eigen::Vector3d t = c.right_from_left.translation * 1e3;
  j["om"] = {om.x(), om.y(), om.z()};
  j["T"] = {t.x(), t.y(), t.z()};
  j["T_unit"] = "mm";
  j["robot_from_left"] = WriteRigid(c.robot_from_left);
  j["rectified"] = c.rectified;
  return j;
}

cv::Mat LoadGreyImage(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) ThrowInputError(path, 0, "image file missing");
  return ReadGreyImageFile(path);  // one InputError, nothing printed by libpng or OpenCV
}

void LoadStereoPair(const StereoFrameInfo& frame, int expected_width, int expected_height, cv::Mat* left,
                    cv::Mat* right) {
  *left = LoadGreyImage(frame.left_path);
  *right = LoadGreyImage(frame.right_path);
  // Each image against the calibrated size first, so the message names the image that is off.
  if (expected_width > 0) {
    for (const auto& [image, path] :
         {std::pair<const cv::Mat*, const std::string*>{left, &frame.left_path},
          std::pair<const cv::Mat*, const std::string*>{right, &frame.right_path}}) {
      if (image->cols != expected_width || image->rows != expected_height)
        ThrowInputError(*path, 0,
                        "size " + std::to_string(image->cols) + "x" + std::to_string(image->rows) +
                            " differs from the calibrated " + std::to_string(expected_width) + "x" +
                            std::to_string(expected_height));
    }
  }
  if (left->size() != right->size()) {
    ThrowInputError(frame.right_path, 0,
                    "size " + std::to_string(right->cols) + "x" + std::to_string(right->rows) +
                        " differs from the left image's " + std::to_string(left->cols) + "x" +
                        std::to_string(left->rows) + " (" + frame.left_path + ")");
  }
}

}  // namespace vismap::datasets
