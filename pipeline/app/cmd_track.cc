// vismap track: the front-end over a dataset (pipeline/stages/track_stage.h).
#include <cstdio>
#include <memory>

#include "pipeline/app/commands.h"
#include "pipeline/core/output_folder.h"
#include "pipeline/stages/track_stage.h"

namespace vismap::app {
namespace {

struct TrackArgs {
  std::string dataset, segment, variant, out;
  bool force = false, overwrite = false;
  int max_frames = 0;
  int threads = 0;
};

void Register(CLI::App& app) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* sub =
      app.add_subcommand("track", "Track a stereo dataset: keyframes/ and local_ba/ in the run folder");
  sub->footer(
      "Writes: RUN/keyframes/ (poses as tracked) and RUN/local_ba/ (after local BA):\n"
      "  keyframes/: frames.csv (status per frame), trajectory_frames.tum, trajectory_keyframes.tum,\n"
      "              keyframes.bin (poses as tracked), manifest.json (counts, lost frames, timings)\n"
      "  local_ba/:  trajectory_frames.tum (the run's trajectory), trajectory_keyframes.tum, map.bin,\n"
      "              map.ply, local_ba.csv, frame_anchors.csv, manifest.json; with odometry fusion\n"
      "              also trajectory_odometry.tum, odometry_factors.csv\n"
      "  loop_candidates/: with the variant's loops.online, the online loop queries in the files of\n"
      "              vismap loops (replaced as a whole)");
  sub->add_option("--dataset", args->dataset, "Dataset descriptor JSON")->required();
  sub->add_option("--segment", args->segment, "Named segment of the descriptor");
  sub->add_option("--variant", args->variant, "Variant file (pipeline/variants/*.json)")->required();
  sub->add_option("--out", args->out, "Run folder")->required();
  sub->add_option("--max-frames", args->max_frames, "Only the first N frames")->check(CLI::Range(1, 1 << 30));
  sub->add_option("--threads", args->threads,
                  "Threads for describing corners where the features stage did not (0: all cores; same bytes)")
      ->check(CLI::Range(0, 256));
  sub->add_flag("--force", args->force, "Recompute even when the manifests match");
  sub->add_flag("--overwrite", args->overwrite, "Write into --out even when it is not a vismap run folder");
  sub->callback([args] {
    ClaimOutputFolder({args->out, "run", args->overwrite, {args->dataset, args->variant}});
    TrackStageInputs in;
    in.dataset_descriptor = args->dataset;
    in.segment = args->segment;
    in.variant = LoadVariant(args->variant);
    in.run_dir = args->out;
    in.force = args->force;
    in.max_frames = args->max_frames;
    in.threads = args->threads;
    const TrackStageResult r = RunTrackStage(in);
    std::printf("%s %s\n", r.skipped ? "up to date:" : "wrote", r.local_ba_dir.c_str());
  });
}

CommandRegistrar registrar("track", Register);

}  // namespace
}  // namespace vismap::app
