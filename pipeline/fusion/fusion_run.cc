#include "pipeline/fusion/fusion_run.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "pipeline/core/errors.h"

namespace vismap::fusion {

FusionRun PrepareFusion(const FusionOptions& options, const StereoDataset& dataset, int num_frames,
                        const std::string& source) {
  FusionRun run;
  run.track = OdometryTrack(dataset.odometry(), dataset.calibration());
  std::vector<double> times;
  for (int i = 0; i < num_frames; ++i) times.push_back(dataset.frames()[i].timestamp);
  if (!options.enabled) {
    run.mode = "vision only (the variant does not enable fusion)";
    return run;
  }
  if (run.track.empty()) {
    run.mode = "vision only (the dataset has no odometry)";
    return run;
  }
  run.covered_frames = CheckOverlap(run.track, times, source);
  run.hook = std::make_unique<OdometryFusion>(options, run.track);
  run.mode = "odometry fusion";
  return run;
}

Json FusionReport(const FusionRun& run) {
  Json j;
  j["mode"] = run.mode;
  j["odometry_samples"] = run.track.size();
  j["covered_frames"] = run.covered_frames;
  if (run.hook) {
    const FusionSummary& s = run.hook->summary();
    j["predictions_from_odometry"] = s.predictions_from_odometry;
    j["frames_on_odometry"] = s.frames_on_odometry;
    j["weak_keyframes"] = s.weak_keyframes;
    j["synthetic_points"] = s.synthetic_points;
    j["synthetic_observations"] = s.synthetic_observations;
    j["odometry_factors"] = s.odometry_factors;
  }
  return j;
}

std::vector<std::pair<double, Rigid3d>> OdometryPoses(const OdometryTrack& track,
                                                      const std::vector<double>& image_times) {
  std::vector<std::pair<double, Rigid3d>> poses;
  Rigid3d left0_from_odom;
  for (double t : image_times) {
    if (!track.Covers(t)) continue;
    const Rigid3d odom_from_left = track.OdomFromLeft(t);
    if (poses.empty()) left0_from_odom = odom_from_left.Inverse();
    poses.emplace_back(t, left0_from_odom * odom_from_left);
  }
  return poses;
}

std::string OdometryFactorsCsv(const std::vector<frontend::RelativePoseFactor>& factors,
                               const frontend::Map& map) {
  std::ostringstream out;
  out << "a,b,a_frame,b_frame,qx,qy,qz,qw,tx,ty,tz";
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) out << ",s" << r << c;
  }
  out << "\n";
  char value[40];
  for (const frontend::RelativePoseFactor& f : factors) {
    if (!map.HasKeyframe(f.a) || !map.HasKeyframe(f.b)) continue;
    out << f.a.value << "," << f.b.value << "," << map.keyframe(f.a).frame_index << ","
        << map.keyframe(f.b).frame_index;
    const Eigen::Quaterniond& q = f.a_from_b.rotation;
    for (double v : {q.x(), q.y(), q.z(), q.w(), f.a_from_b.translation.x(), f.a_from_b.translation.y(),
                     f.a_from_b.translation.z()}) {
      std::snprintf(value, sizeof(value), ",%.17g", v);
      out << value;
    }
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) {
        std::snprintf(value, sizeof(value), ",%.17g", f.sqrt_information(r, c));
        out << value;
      }
    }
    out << "\n";
  }
  return out.str();
}

std::vector<frontend::RelativePoseFactor> ReadOdometryFactorsCsv(const std::string& path,
                                                                 const frontend::Map& map) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, 0, "cannot open the odometry factors (re-run the track stage)");
  std::map<int, frontend::KeyframeId> keyframe_of_frame;
  for (const auto& [id, kf] : map.keyframes()) keyframe_of_frame[kf.frame_index] = id;
  const std::string header = OdometryFactorsCsv({}, map);  // the header line and its newline
  std::vector<frontend::RelativePoseFactor> factors;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1) {
      if (line + "\n" != header) ThrowInputError(path, 1, "not an odometry factors file (wrong header)");
      continue;
    }
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) {
      char* end = nullptr;
      const double x = std::strtod(field.c_str(), &end);
      if (field.empty() || *end != '\0' || !std::isfinite(x))
        ThrowInputError(path, number, "field " + std::to_string(v.size() + 1) + " is not a finite number");
      v.push_back(x);
    }
    if (v.size() != 47) ThrowInputError(path, number, "expected 47 comma-separated numbers");
    frontend::RelativePoseFactor f;
    for (int k : {2, 3}) {
      const std::string name = k == 2 ? "a_frame" : "b_frame";
      if (!(v[k] >= 0 && v[k] < 2e9) || v[k] != std::floor(v[k]))
        ThrowInputError(path, number, name + " is not a frame index");
      const auto it = keyframe_of_frame.find(static_cast<int>(v[k]));
      if (it == keyframe_of_frame.end())
        ThrowInputError(path, number,
                        name + " " + std::to_string(static_cast<int>(v[k])) + " is no keyframe of the map");
      (k == 2 ? f.a : f.b) = it->second;
    }
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-6)
      ThrowInputError(path, number, "the rotation is not a unit quaternion");
    f.a_from_b = Rigid3d(q, Eigen::Vector3d(v[8], v[9], v[10]));
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) f.sqrt_information(r, c) = v[11 + 6 * r + c];
    }
    factors.push_back(f);
  }
  if (number == 0) ThrowInputError(path, 0, "empty (not an odometry factors file)");
  return factors;
}

}  // namespace vismap::fusion
