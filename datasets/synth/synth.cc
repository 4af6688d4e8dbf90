#include "datasets/synth/synth.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "datasets/descriptor.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/output_folder.h"
#include "pipeline/core/version.h"

namespace vismap::synth {
namespace fs = std::filesystem;

namespace {

// The SVS intrinsics of RAWSEEDS.md (public converters), scaled to the image size.
StereoCalibration MakeCalibration(const SynthConfig& c) {
  StereoCalibration calibration;
  const double scale = c.width / 640.0;
  auto camera = [&](double f, double cx, double cy, std::array<double, 5> kc) {
    PinholeCamera p;
    p.width = c.width;
    p.height = c.height;
    p.fx = p.fy = f * scale;
    // Principal points scaled about the pixel-centre convention.
    p.cx = (cx + 0.5) * scale - 0.5;
    p.cy = (cy + 0.5) * (c.height / 480.0) - 0.5;
    p.kc = kc;
    return p;
  };
  calibration.left = camera(669.0, 323.0, 238.0, {-0.294, 0.135, 0.0016, 0.0012, 0.0});
  calibration.right = camera(664.0, 309.0, 232.0, {-0.282, 0.101, 0.0004, -0.001, 0.0});
  const Eigen::Matrix3d rotation = So3Exp(Eigen::Vector3d(0.001, 0.006, -0.005));
  // The right camera centre sits baseline metres along the left camera's x axis.
  calibration.right_from_left = Rigid3d(rotation, -rotation * Eigen::Vector3d(c.baseline_m, 0, 0));
  calibration.robot_from_left =
      Rigid3d(datasets::RobotFromOpticalRotation(), Eigen::Vector3d(-0.020, c.left_y_m, c.camera_height_m));
  calibration.rectified = false;
  return calibration;
}

std::string Stamp(int64_t us) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%" PRId64 ".%06" PRId64, us / 1000000, us % 1000000);
  return buffer;
}

void WriteText(const std::string& path, const std::string& text) { AtomicWriteFile(path, text); }

int64_t FolderBytes(const std::string& dir) {
  int64_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) bytes += static_cast<int64_t>(e.file_size());
  return bytes;
}

}  // namespace

std::string SessionPrefix(const SynthConfig& config) {
  return "Synth_" + config.preset + "_s" + std::to_string(config.seed);
}

Scene BuildScene(const SynthConfig& config) {
  Scene scene;
  scene.config = config;
  scene.world = std::make_unique<World>(FloorPlan(config.free_space, config.cell_m));
  World& world = *scene.world;
  world.wall_height = config.wall_height_m;
  Rng rng(Mix64(config.seed * 1000003ULL + 17));
  auto& walls = world.plan.mutable_walls();
  for (size_t i = 0; i < walls.size(); ++i) {
    WallSegment& w = walls[i];
    w.texture = static_cast<int>(i);
    WallTextureRequest request;
    request.length = w.Length();
    request.height = config.wall_height_m;
    request.wall_index = static_cast<int>(i);
    request.markers = true;
    const Eigen::Vector2d a = w.Start(), dir = (w.End() - w.Start()).normalized();
    for (double u = 0.25; u < request.length + 0.5; u += 0.5) {
      const Eigen::Vector2d p = a + std::min(u, request.length) * dir + 0.05 * w.Normal();
      request.style_per_half_metre.push_back(config.StyleAt(p.x(), p.y()));
    }
    Rng wall_rng(rng.Next());
    world.wall_textures.push_back(MakeWallTexture(request, config.wall_texel_m, &wall_rng, &world.markers));
  }
  const double width = world.plan.max_x() - world.plan.min_x(),
               depth = world.plan.max_y() - world.plan.min_y();
  Rng floor_rng(rng.Next()), ceiling_rng(rng.Next());
  TexturePyramid floor = MakeFloorTexture(width, depth, config.floor_texel_m, &floor_rng);
  TexturePyramid ceiling = MakeCeilingTexture(width, depth, config.ceiling_texel_m, &ceiling_rng);
  // Where the walls are white, so are floor and ceiling: nothing to track (thesis §6.2).
  for (const StyleZone& z : config.zones) {
    if (z.style != WallStyle::kWhite) continue;
    for (auto* t : {&floor, &ceiling}) {
      cv::Mat level0 = t->level0().clone();
      const double texel = t->texel();
      const cv::Rect r(static_cast<int>((z.area.x0 - world.plan.min_x()) / texel),
                       static_cast<int>((z.area.y0 - world.plan.min_y()) / texel),
                       static_cast<int>((z.area.x1 - z.area.x0) / texel),
                       static_cast<int>((z.area.y1 - z.area.y0) / texel));
      const cv::Rect clipped = r & cv::Rect(0, 0, level0.cols, level0.rows);
      if (clipped.area() > 0) level0(clipped).setTo(t == &floor ? 150 : 225);
      *t = TexturePyramid(level0, texel);
    }
  }
  world.floor = floor;
  world.ceiling = ceiling;
  scene.trajectory = std::make_unique<Trajectory>(config.motion, Mix64(config.seed * 7919ULL + 3));
  scene.calibration = MakeCalibration(config);
  return scene;
}

Rigid3d WorldFromLeft(const Scene& scene, double t) {
  return scene.trajectory->WorldFromRobot(t) * scene.calibration.robot_from_left;
}

int64_t FrameTimeUs(const SynthConfig& config, int k) {
  return static_cast<int64_t>(std::llround(k * 1e6 / config.rate_hz));
}

RenderOptions FrameRenderOptions(const Scene& scene, int k, bool right_camera) {
  const SynthConfig& config = scene.config;
  const double t = FrameTimeUs(config, k) * 1e-6;
  RenderOptions options;
  options.noise_sigma = config.noise_sigma;
  options.gain = config.exposure_change
                     ? 1.0 + config.exposure_amplitude * std::sin(2 * 3.14159265358979 * t / 23.0)
                     : 1.0;
  options.blur_px = config.motion_blur ? std::abs(scene.trajectory->YawRate(t)) * config.exposure_s *
                                             scene.calibration.left.fx
                                       : 0.0;
  options.noise_seed = Mix64(config.seed ^ (static_cast<uint64_t>(k) << 20) ^ (right_camera ? 0xB1 : 0xA1));
  return options;
}

SynthSummary WriteSynthDataset(const SynthConfig& config, const std::string& out_dir) {
  Stopwatch total;
  SynthSummary summary;
  const Scene scene = BuildScene(config);
  const Trajectory& trajectory = *scene.trajectory;
  const std::string prefix = SessionPrefix(config);
  StagingDir staging(out_dir);
  const std::string root = staging.path();
  WriteOwnerMarker(root, "dataset");
  fs::create_directories(root + "/SVS_L");
  fs::create_directories(root + "/SVS_R");
  fs::create_directories(root + "/" + prefix + "-LISTS");

  // Frame times in whole microseconds; some frames dropped (both or right only).
  int frame_count = static_cast<int>(std::floor(trajectory.duration() * config.rate_hz)) + 1;
  if (config.max_frames > 0) frame_count = std::min(frame_count, config.max_frames);
  Rng drop_rng(Mix64(config.seed * 31ULL + 5));
  std::vector<int> drop(frame_count, 0);  // 1 both, 2 right only
  for (int k = 0; k < config.dropped_frames + config.dropped_right && frame_count > 20; ++k)
    drop[drop_rng.Int(10, frame_count - 10)] = k < config.dropped_frames ? 1 : 2;

  const CameraRays left_rays(scene.calibration.left), right_rays(scene.calibration.right);
  const Rigid3d left_from_right = scene.calibration.right_from_left.Inverse();
  RenderScratch left_scratch, right_scratch;
  std::string left_csv, right_csv, left_lst, right_lst, tum;
  char line[256];
  Progress progress("synth " + config.preset, frame_count);
  const std::vector<int> png_params = {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                                       cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY};
  for (int k = 0; k < frame_count; ++k) {
    progress.Tick();
    if (drop[k] == 1) continue;
    const int64_t us = FrameTimeUs(config, k);
    const double t = us * 1e-6;
    const Rigid3d world_from_left = WorldFromLeft(scene, t);
    const Rigid3d world_from_right = world_from_left * left_from_right;
    const std::string stamp = Stamp(config.t0_us + us);
    const std::string left_name = "SVS_L_" + stamp + ".png", right_name = "SVS_R_" + stamp + ".png";
    cv::Mat left, right;
    Stopwatch render_clock;
    // Left and right on the two cores; every pixel depends only on its inputs (deterministic).
    std::thread right_thread([&] {
      if (drop[k] != 2)
        right = Render(*scene.world, right_rays, world_from_right, FrameRenderOptions(scene, k, true),
                       &right_scratch);
    });
    left =
        Render(*scene.world, left_rays, world_from_left, FrameRenderOptions(scene, k, false), &left_scratch);
    right_thread.join();
    summary.render_seconds += render_clock.Seconds();
    Stopwatch write_clock;
    // Encoded in memory and written by AtomicWriteFile: a full disk is one InputError, never
    // a libpng message or an exception escaping a thread.
    std::vector<uint8_t> right_png;
    bool right_encoded = true;
    std::thread encode_right([&] {
      if (!right.empty()) right_encoded = cv::imencode(".png", right, right_png, png_params);
    });
    std::vector<uint8_t> left_png;
    const bool left_encoded = cv::imencode(".png", left, left_png, png_params);
    encode_right.join();
    VISMAP_CHECK(left_encoded && right_encoded, "PNG encoding of a rendered frame failed");
    AtomicWriteFile(root + "/SVS_L/" + left_name, std::string(left_png.begin(), left_png.end()));
    if (!right.empty())
      AtomicWriteFile(root + "/SVS_R/" + right_name, std::string(right_png.begin(), right_png.end()));
    summary.write_seconds += write_clock.Seconds();
    left_csv += stamp + "\n";
    left_lst += left_name + "\n";
    if (!right.empty()) {
      right_csv += stamp + "\n";
      right_lst += right_name + "\n";
    }
    const Eigen::Quaterniond& q = world_from_left.rotation;
    std::snprintf(line, sizeof(line), "%s %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", stamp.c_str(),
                  world_from_left.translation.x(), world_from_left.translation.y(),
                  world_from_left.translation.z(), q.x(), q.y(), q.z(), q.w());
    tum += line;
    ++summary.frames;
  }
  progress.Done();
  Stopwatch write_clock;
  WriteText(root + "/" + prefix + "-LISTS/" + prefix + "-SVS_L.csv", left_csv);
  WriteText(root + "/" + prefix + "-LISTS/" + prefix + "-SVS_R.csv", right_csv);
  WriteText(root + "/" + prefix + "-LISTS/" + prefix + "-SVS_L.lst", left_lst);
  WriteText(root + "/" + prefix + "-LISTS/" + prefix + "-SVS_R.lst", right_lst);
  WriteText(
      root + "/" + prefix + "-CAMERA_POSES.tum",
      "# timestamp tx ty tz qx qy qz qw: world_from_left (SVS_L optical frame), building frame, z up\n" +
          tum);

  // Ground truth: -GT-extended at 5 Hz (t, x, y, theta), -GROUNDTRUTH at 48 Hz with covariance.
  const double t_end = (frame_count - 1) / config.rate_hz;
  std::string gt_extended, gt;
  for (int64_t us = 13000; us * 1e-6 <= t_end; us += 200000) {
    const PlanarPose p = trajectory.Planar(us * 1e-6);
    std::snprintf(line, sizeof(line), "%s, %.6f, %.6f, %.6f\n", Stamp(config.t0_us + us).c_str(), p.x, p.y,
                  WrapAngle(p.theta));
    gt_extended += line;
  }
  for (int64_t k = 0; std::llround(k * 1e6 / 48.0) * 1e-6 <= t_end; ++k) {
    const int64_t us = std::llround(k * 1e6 / 48.0);
    const PlanarPose p = trajectory.Planar(us * 1e-6);
    std::snprintf(line, sizeof(line),
                  "%s,%.6f,%.6f,%.6f,0.000001,0.000000,0.000000,0.000000,0.000001,0.000000,0.000000,0.000000,"
                  "0.000001\n",
                  Stamp(config.t0_us + us).c_str(), p.x, p.y, WrapAngle(p.theta));
    gt += line;
  }
  WriteText(root + "/" + prefix + "-GT-extended.csv", gt_extended);
  WriteText(root + "/" + prefix + "-GROUNDTRUTH.csv", gt);
  // Odometry with the error model.
  std::string odometry;
  const OdometryErrorModel model = config.odometry.Scaled(config.odometry_noise_scale);
  for (const OdometryRow& r : SimulateOdometry(trajectory, model, 0.0, Mix64(config.seed * 131ULL + 7))) {
    if (r.t > t_end + 0.5) break;
    const int64_t us = std::llround(r.t * 1e6);
    std::snprintf(line, sizeof(line), "%s,%" PRId64 ",%" PRId64 ",%" PRId64 ",%.6f,%.6f,%.6f\n",
                  Stamp(config.t0_us + us).c_str(), r.counter, r.ticks_right, r.ticks_left, r.x, r.y,
                  r.theta);
    odometry += line;
  }
  WriteText(root + "/" + prefix + "-ODOMETRY_XYT.csv", odometry);

  // Floor plan, world, descriptor.
  const Json plan = scene.world->plan.ToJson();
  WriteJsonFile(root + "/floorplan.json", plan);
  scene.world->plan.WritePng(root + "/floorplan.png", trajectory.Polyline(0.2), 20.0);
  Json world = config.ToJson();
  world["generator"] = {{"tool", "vismap synth"}, {"version", ToolVersion()}};
  world["path_length_m"] = trajectory.length();
  world["frames"] = {{"rendered", summary.frames}, {"timeline", frame_count}};
  Json markers = Json::array();
  for (const MarkerCorner& m : scene.world->markers) {
    const Eigen::Vector3d p = scene.world->MarkerPoint(m);
    markers.push_back({p.x(), p.y(), p.z()});
  }
  world["marker_corners_in_world"] = markers;
  world["frames_of_reference"] =
      "building: x, y horizontal, z up, floor at z = 0; robot: x forward, y left, z up; ground truth is the "
      "robot "
      "origin (x, y, theta); odometry frame = the robot at the first odometry sample; camera poses are "
      "world_from_left";
  WriteJsonFile(root + "/world.json", world);
  Json descriptor = {{"name", prefix},
                     {"reader", "rawseeds"},
                     {"comment", "written by vismap synth --preset " + config.preset + " --seed " +
                                     std::to_string(config.seed)},
                     {"root", "."},
                     {"prefix", prefix},
                     {"image_list", "lists"},
                     {"pair_tolerance_s", 0.001},
                     {"odometry", {{"path", prefix + "-ODOMETRY_XYT.csv"}, {"mirror_y", false}}},
                     {"ground_truth", {{"path", prefix + "-GT-extended.csv"}, {"format", "rawseeds"}}},
                     {"extra_files",
                      {{"camera_poses_tum", prefix + "-CAMERA_POSES.tum"},
                       {"groundtruth_48hz", prefix + "-GROUNDTRUTH.csv"},
                       {"floorplan", "floorplan.json"},
                       {"floorplan_png", "floorplan.png"},
                       {"world", "world.json"}}},
                     {"calibration", datasets::WriteBouguetCalibration(scene.calibration)}};
  WriteJsonFile(root + "/dataset.json", descriptor);
  summary.write_seconds += write_clock.Seconds();
  summary.bytes = FolderBytes(root);
  summary.path_length_m = trajectory.length();
  staging.Commit();
  summary.descriptor_path = out_dir + "/dataset.json";
  summary.total_seconds = total.Seconds();
  return summary;
}

}  // namespace vismap::synth
