// `vismap features --dataset D --out RUN`: stage 1 (pipeline/stages/features_stage.h).
#include <cstdio>

#include "pipeline/app/commands.h"
#include "pipeline/core/config.h"
#include "pipeline/core/output_folder.h"
#include "pipeline/stages/features_stage.h"

namespace {

struct FeaturesArgs {
  std::string dataset;
  std::string out;
  std::string config;
  std::string segment;
  int threads = 0;
  int max_frames = 0;
  bool force = false, overwrite = false;
};

void RunFeaturesCommand(const FeaturesArgs& args) {
  vismap::stages::FeaturesStageOptions options;
  if (!args.config.empty()) {
    const vismap::Json json = vismap::ReadJsonFile(args.config);
    // A variant file may hold more than features; only its "features" object is read here.
    const vismap::Json section = json.contains("features") ? json["features"] : json;
    options.features = vismap::features::FeatureOptions::FromJson(section, args.config);
  }
  vismap::ClaimOutputFolder({args.out, "run", args.overwrite, {args.dataset, args.config}});
  options.segment = args.segment;
  options.threads = args.threads;
  options.max_frames = args.max_frames;
  options.force = args.force;
  const vismap::stages::FeaturesStageSummary s = vismap::stages::RunFeaturesStage(args.dataset, args.out, options);
  std::printf("frames=%d computed=%d resumed=%d skipped=%d seconds=%.2f ms_per_frame=%.1f\n", s.frames, s.computed,
              s.reused, s.skipped ? 1 : 0, s.seconds, s.mean_frame_ms);
}

}  // namespace

static vismap::app::CommandRegistrar registrar("features", [](CLI::App& app) {
  auto args = std::make_shared<FeaturesArgs>();
  CLI::App* sub = app.add_subcommand("features", "Stage 1: corners per frame (+ their SURF descriptors, patches, SURF blobs on request)");
  sub->footer(
      "Writes: RUN/features/ (one rename when complete; RUN/features.partial/ while running,\n"
      "resumed after an interruption):\n"
      "  frames/NNNNNN.bin  per frame and camera: corners; the left corners' SURF descriptors\n"
      "                     when corner_surf_scale > 0 (both cameras: \"corner_surf_cameras\": \"both\");\n"
      "                     patches with \"patches\": true; SURF blobs with \"surf_keypoints\": true\n"
      "  manifest.json      options, input hashes, counts, timings");
  sub->add_option("--dataset", args->dataset, "Dataset descriptor JSON")->required();
  sub->add_option("--out", args->out, "Run directory (features/ is written inside)")->required();
  sub->add_option("--config", args->config, "JSON with feature options (its \"features\" object if present)");
  sub->add_option("--segment", args->segment, "Segment of the descriptor to use");
  sub->add_option("--max-frames", args->max_frames, "Only the first N frames (0: all)")->check(CLI::Range(1, 1 << 30));
  sub->add_option("--threads", args->threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 256));
  sub->add_flag("--force", args->force, "Recompute even when the manifest matches");
  sub->add_flag("--overwrite", args->overwrite, "Write into --out even when it is not a vismap run folder");
  sub->callback([args] { RunFeaturesCommand(*args); });
});
