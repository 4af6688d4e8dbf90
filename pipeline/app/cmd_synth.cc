// `vismap synth --preset {tiny,icg,bicocca} --seed N --out DIR [options]`: a synthetic
// stereo dataset in the Rawseeds layout (datasets/README.md).
#include <cstdio>

#include "datasets/synth/synth.h"
#include "pipeline/app/commands.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/output_folder.h"

namespace {

struct SynthArgs {
  std::string preset = "tiny";
  uint64_t seed = 1;
  std::string out;
  int max_frames = 0;
  int laps = 0;
  int width = 0, height = 0;
  double rate_hz = 0, noise = 0, odometry_noise = 0;
  bool no_blur = false, no_exposure = false, overwrite = false;
  // Which options were given: a given value is checked, never replaced by the default.
  bool has_laps = false, has_width = false, has_height = false, has_rate = false, has_noise = false,
       has_odometry_noise = false;
};

void RunSynth(const SynthArgs& a) {
  vismap::synth::SynthConfig config = vismap::synth::PresetConfig(a.preset);
  config.seed = a.seed;
  if (a.max_frames < 0) vismap::ThrowInputError("--max-frames", 0, "must be >= 0 (0 = the whole path)");
  config.max_frames = a.max_frames;
  if (a.has_laps) {
    if (!config.motion.closed)
      vismap::ThrowInputError("--laps", 0, "preset '" + a.preset + "' is not a loop");
    if (a.laps < 1 || a.laps > 100) vismap::ThrowInputError("--laps", 0, "must be in 1..100");
    config.motion.laps = a.laps;
  }
  if (a.has_width || a.has_height) {
    const int width = a.has_width ? a.width : config.width, height = a.has_height ? a.height : config.height;
    if (width < 64 || height < 48 || width > 8192 || height > 8192)
      vismap::ThrowInputError("--width/--height", 0, "must be from 64 x 48 to 8192 x 8192");
    config.width = width;
    config.height = height;
  }
  if (a.has_rate) {
    if (!(a.rate_hz > 0 && a.rate_hz <= 100)) vismap::ThrowInputError("--rate", 0, "must be in (0, 100] Hz");
    config.rate_hz = a.rate_hz;
  }
  if (a.has_noise) {
    if (!(a.noise >= 0 && a.noise <= 100))
      vismap::ThrowInputError("--noise", 0, "must be in [0, 100] grey levels");
    config.noise_sigma = a.noise;
  }
  if (a.has_odometry_noise) {
    if (!(a.odometry_noise >= 0 && a.odometry_noise <= 1000))
      vismap::ThrowInputError("--odometry-noise", 0, "must be in [0, 1000] (0 = exact odometry)");
    config.odometry_noise_scale = a.odometry_noise;
  }
  config.motion_blur = !a.no_blur;
  config.exposure_change = !a.no_exposure;
  vismap::CheckOutputFolder({a.out, "dataset", a.overwrite, {}});
  const vismap::synth::SynthSummary s = vismap::synth::WriteSynthDataset(config, a.out);
  char line[512];
  std::snprintf(line, sizeof(line),
                "synth %s seed %llu: %d stereo frames, %.1f m, render %.2f s (%.1f stereo frames/s), "
                "write %.2f s, total %.2f s, %.1f MB -> %s",
                a.preset.c_str(), static_cast<unsigned long long>(a.seed), s.frames, s.path_length_m,
                s.render_seconds, s.frames / std::max(1e-9, s.render_seconds), s.write_seconds,
                s.total_seconds, s.bytes / 1e6, s.descriptor_path.c_str());
  vismap::LogInfo(line);
}

}  // namespace

static vismap::app::CommandRegistrar registrar("synth", [](CLI::App& app) {
  auto a = std::make_shared<SynthArgs>();
  auto* sub = app.add_subcommand("synth", "Render a synthetic stereo dataset in the Rawseeds layout");
  sub->footer(
      "Writes: --out/ (replaced as a whole), the Rawseeds layout:\n"
      "  dataset.json                      the descriptor to pass to vismap run\n"
      "  SVS_L/, SVS_R/, PREFIX-LISTS/     the stereo PNGs and their lists\n"
      "  PREFIX-GT-extended.csv            ground truth of the robot (t, x, y, theta)\n"
      "  PREFIX-GROUNDTRUTH.csv            the same at 48 Hz with covariance\n"
      "  PREFIX-ODOMETRY_XYT.csv           wheel odometry\n"
      "  PREFIX-CAMERA_POSES.tum           the true left-camera poses\n"
      "  floorplan.json, floorplan.png, world.json\n"
      "(PREFIX = Synth_<preset>_s<seed>)");
  sub->add_option("--preset", a->preset, "tiny | icg | bicocca")
      ->check(CLI::IsMember({"tiny", "icg", "bicocca"}));
  sub->add_option("--seed", a->seed, "Random seed (world, path, noise)")
      ->check(CLI::Validator(
          [](std::string& v) {
            return !v.empty() && v.size() <= 19 && v.find_first_not_of("0123456789") == std::string::npos
                       ? std::string()
                       : "must be an integer in 0..10^19";
          },
          "UINT"));
  sub->add_option("--out", a->out, "Output folder (replaced atomically)")->required();
  sub->add_flag("--overwrite", a->overwrite, "Replace --out even when it is not a vismap dataset");
  sub->add_option("--max-frames", a->max_frames, "Stop after this many frames (0 = the whole path)");
  auto* laps =
      sub->add_option("--laps", a->laps, "Loops: how often the loop is driven (preset default otherwise)");
  auto* width = sub->add_option("--width", a->width, "Image width (intrinsics scale with it)");
  auto* height = sub->add_option("--height", a->height, "Image height");
  auto* rate = sub->add_option("--rate", a->rate_hz, "Frame rate [Hz]");
  auto* noise = sub->add_option("--noise", a->noise, "Sensor noise sigma [grey levels] (default 1.5)");
  auto* odometry =
      sub->add_option("--odometry-noise", a->odometry_noise, "Scale of the odometry error model (0 = exact)");
  sub->add_flag("--no-blur", a->no_blur, "No motion blur");
  sub->add_flag("--no-exposure", a->no_exposure, "No exposure change");
  sub->callback([a, laps, width, height, rate, noise, odometry] {
    a->has_laps = laps->count() > 0;
    a->has_width = width->count() > 0;
    a->has_height = height->count() > 0;
    a->has_rate = rate->count() > 0;
    a->has_noise = noise->count() > 0;
    a->has_odometry_noise = odometry->count() > 0;
    RunSynth(*a);
  });
});
