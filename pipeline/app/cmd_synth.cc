// `vismap synth --preset {tiny,icg,bicocca} --seed N --out DIR [options]`: a synthetic
// stereo dataset in the Rawseeds layout (datasets/README.md).
#include <cstdio>

#include "datasets/synth/synth.h"
#include "pipeline/app/commands.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"

namespace {

struct SynthArgs {
  std::string preset = "tiny";
  uint64_t seed = 1;
  std::string out;
  int max_frames = 0;
  int laps = 0;
  int width = 0, height = 0;
  double rate_hz = 0, noise = -1, odometry_noise = -1;
  bool no_blur = false, no_exposure = false;
};

void RunSynth(const SynthArgs& a) {
  vismap::synth::SynthConfig config = vismap::synth::PresetConfig(a.preset);
  config.seed = a.seed;
  if (a.max_frames < 0) throw vismap::InputError("--max-frames: must be >= 0");
  config.max_frames = a.max_frames;
  if (a.laps != 0) {
    if (!config.motion.closed) throw vismap::InputError("--laps: preset '" + a.preset + "' is not a loop");
    if (a.laps < 1) throw vismap::InputError("--laps: must be >= 1");
    config.motion.laps = a.laps;
  }
  if (a.width != 0 || a.height != 0) {
    if (a.width < 64 || a.height < 48) throw vismap::InputError("--width/--height: at least 64 x 48");
    config.width = a.width;
    config.height = a.height;
  }
  if (a.rate_hz != 0) {
    if (!(a.rate_hz > 0 && a.rate_hz <= 100)) throw vismap::InputError("--rate: must be in (0, 100] Hz");
    config.rate_hz = a.rate_hz;
  }
  if (a.noise >= 0) config.noise_sigma = a.noise;
  if (a.odometry_noise >= 0) config.odometry_noise_scale = a.odometry_noise;
  config.motion_blur = !a.no_blur;
  config.exposure_change = !a.no_exposure;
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
  sub->add_option("--preset", a->preset, "tiny | icg | bicocca")->check(CLI::IsMember({"tiny", "icg", "bicocca"}));
  sub->add_option("--seed", a->seed, "Random seed (world, path, noise)");
  sub->add_option("--out", a->out, "Output folder (replaced atomically)")->required();
  sub->add_option("--max-frames", a->max_frames, "Stop after this many frames (0 = the whole path)");
  sub->add_option("--laps", a->laps, "Loops: how often the loop is driven (preset default otherwise)");
  sub->add_option("--width", a->width, "Image width (intrinsics scale with it)");
  sub->add_option("--height", a->height, "Image height");
  sub->add_option("--rate", a->rate_hz, "Frame rate [Hz]");
  sub->add_option("--noise", a->noise, "Sensor noise sigma [grey levels] (default 1.5)");
  sub->add_option("--odometry-noise", a->odometry_noise, "Scale of the odometry error model (0 = exact)");
  sub->add_flag("--no-blur", a->no_blur, "No motion blur");
  sub->add_flag("--no-exposure", a->no_exposure, "No exposure change");
  sub->callback([a] { RunSynth(*a); });
});
