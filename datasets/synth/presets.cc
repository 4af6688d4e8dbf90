#include "datasets/synth/presets.h"

#include "pipeline/core/errors.h"

namespace vismap::synth {
namespace {

// Corridors of width w around each segment of a polyline through `points` (closed or not).
void AddCorridors(const std::vector<Eigen::Vector2d>& points, bool closed, double w,
                  std::vector<Rect>* rects) {
  const size_t n = points.size();
  for (size_t i = 0; i + (closed ? 0 : 1) < n; ++i) {
    const Eigen::Vector2d a = points[i], b = points[(i + 1) % n];
    rects->push_back({std::min(a.x(), b.x()) - w / 2, std::min(a.y(), b.y()) - w / 2,
                      std::max(a.x(), b.x()) + w / 2, std::max(a.y(), b.y()) + w / 2});
  }
}

SynthConfig Tiny() {
  SynthConfig c;
  c.preset = "tiny";
  c.rate_hz = 7.5;
  c.baseline_m = 0.12;
  c.left_y_m = 0.06;
  // A ring of 2 m corridors around a 4 x 1 m block: centre line 6 x 3 m (18 m).
  c.motion.waypoints = {{1, 1}, {7, 1}, {7, 4}, {1, 4}};
  c.motion.closed = true;
  c.motion.laps = 1;
  c.motion.overlap_m = 1.5;
  c.motion.corner_radius = 0.6;
  c.motion.bump_every_m = 6.0;
  AddCorridors(c.motion.waypoints, true, 2.0, &c.free_space);
  return c;
}

SynthConfig Icg() {
  SynthConfig c;
  c.preset = "icg";
  c.rate_hz = 7.5;
  c.baseline_m = 0.12;
  c.left_y_m = 0.06;
  // A 69 m loop with six tight corners (one concave), driven four times.
  c.motion.waypoints = {{0, 0}, {22, 0}, {22, 8}, {15, 8}, {15, 12.5}, {0, 12.5}};
  c.motion.closed = true;
  c.motion.laps = 4;
  c.motion.overlap_m = 0.0;
  c.motion.corner_radius = 0.45;
  // 4,600 frames at 7.5 Hz for 272.8 m (SPEC.md) is 0.445 m/s on average for a robot that drives
  // 0.5 m/s: it slows in the curves. 23 deg/s there gives the thesis's frame count (4,597).
  c.motion.max_yaw_rate_deg_s = 23.0;
  c.motion.jerk_amplitude = 0.006;
  c.motion.jerks_per_100m = 4.0;
  c.motion.bump_every_m = 12.0;
  AddCorridors(c.motion.waypoints, true, 2.2, &c.free_space);
  c.free_space.push_back({18.0, 2.0, 24.0, 6.0});  // a wider hall on the east side
  c.zones.push_back({{-2, 11, 8, 14}, WallStyle::kBrick});
  c.dropped_frames = 6;
  c.dropped_right = 2;
  return c;
}

SynthConfig Bicocca() {
  SynthConfig c;
  c.preset = "bicocca";
  c.rate_hz = 15.0;
  c.baseline_m = 0.18;
  c.left_y_m = 0.098;  // RAWSEEDS.md arrangement 04
  c.camera_height_m = 0.745;
  // Wide hallway -> long weak corridor east -> north corridor ending in a white wall -> long
  // corridor west -> back south into the hallway (thesis §6.2, Fig. 6.3): about 190 m.
  c.motion.waypoints = {{2, 2},   {11, 2}, {11, 9}, {4, 9}, {4, 5}, {63, 5},
                        {63, 25}, {9, 25}, {9, 7},  {2, 7}, {2, 3}};
  c.motion.closed = false;
  c.motion.corner_radius = 0.9;
  c.motion.bump_every_m = 20.0;
  c.free_space = {{0, 0, 14, 12},    // the wide hallway
                  {14, 4, 64, 6},    // C1, east, weakly textured
                  {62, 4, 64, 30},   // C2, north, ends 5 m past the turn in a white wall
                  {8, 24, 64, 26},   // C3, west
                  {8, 12, 10, 26}};  // C4, south into the hallway
  c.zones = {{{14.5, 3, 61.5, 7}, WallStyle::kWeak},
             {{60, 22.5, 66, 31}, WallStyle::kWhite},
             {{20, 23, 40, 27}, WallStyle::kBrick}};
  return c;
}

}  // namespace

std::vector<std::string> PresetNames() { return {"tiny", "icg", "bicocca"}; }

SynthConfig PresetConfig(const std::string& name) {
  if (name == "tiny") return Tiny();
  if (name == "icg") return Icg();
  if (name == "bicocca") return Bicocca();
  throw InputError("--preset: unknown preset '" + name + "' (tiny, icg, bicocca)");
}

WallStyle SynthConfig::StyleAt(double x, double y) const {
  for (const StyleZone& z : zones)
    if (x >= z.area.x0 && x <= z.area.x1 && y >= z.area.y0 && y <= z.area.y1) return z.style;
  return WallStyle::kRich;
}

Json SynthConfig::ToJson() const {
  Json free = Json::array();
  for (const Rect& r : free_space) free.push_back({r.x0, r.y0, r.x1, r.y1});
  Json zone_list = Json::array();
  for (const StyleZone& z : zones)
    zone_list.push_back(
        {{"area", {z.area.x0, z.area.y0, z.area.x1, z.area.y1}}, {"style", WallStyleName(z.style)}});
  return Json{{"preset", preset},
              {"seed", seed},
              {"camera",
               {{"rate_hz", rate_hz},
                {"baseline_m", baseline_m},
                {"left_y_m", left_y_m},
                {"height_m", camera_height_m},
                {"width", width},
                {"height", height},
                {"noise_sigma", noise_sigma},
                {"motion_blur", motion_blur},
                {"exposure_s", exposure_s},
                {"exposure_change", exposure_change},
                {"exposure_amplitude", exposure_amplitude},
                {"max_frames", max_frames},
                {"dropped_frames", dropped_frames},
                {"dropped_right", dropped_right}}},
              {"building",
               {{"free_space_rects", free},
                {"style_zones", zone_list},
                {"wall_height_m", wall_height_m},
                {"wall_texel_m", wall_texel_m},
                {"floor_texel_m", floor_texel_m},
                {"ceiling_texel_m", ceiling_texel_m},
                {"cell_m", cell_m}}},
              {"motion", motion.ToJson()},
              {"odometry", odometry.Scaled(odometry_noise_scale).ToJson()},
              {"odometry_noise_scale", odometry_noise_scale},
              {"t0_us", t0_us}};
}

}  // namespace vismap::synth
