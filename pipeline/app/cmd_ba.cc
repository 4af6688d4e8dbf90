// vismap ba: loop correction of a finished run (pipeline/stages/full_ba_stage.h).
#include <cstdio>
#include <memory>

#include "pipeline/app/commands.h"
#include "pipeline/stages/full_ba_stage.h"
#include "pipeline/stages/variant.h"

namespace vismap::app {
namespace {

struct BaArgs {
  std::string run, variant;
  bool force = false;
  int threads = 0;
};

void Register(CLI::App& app) {
  auto args = std::make_shared<BaArgs>();
  CLI::App* sub = app.add_subcommand(
      "ba",
      "Loop correction: merge duplicates, pose graph and full-loop BA over RUN/local_ba with "
      "RUN/loop_candidates/loops.json -> RUN/full_ba");
  sub->footer(
      "Writes: RUN/full_ba/ (replaced as a whole):\n"
      "  trajectory_frames.tum, trajectory_keyframes.tum  after loop correction (world_from_left)\n"
      "  map.bin, map.ply                                 the corrected map\n"
      "  loop_correction.csv                              per loop: candidates, merged, rejected\n"
      "  last_camera.png                                  before/after top view (Fig. 6.17)\n"
      "  manifest.json                                    counts, timings, ATE before/after");
  sub->add_option("--run", args->run, "Run folder (with local_ba/ and loop_candidates/)")->required();
  sub->add_option("--variant", args->variant,
                  "Variant file whose \"full_ba\" object sets the options (else defaults)");
  sub->add_flag("--force", args->force, "Recompute even when the manifest matches");
  sub->add_option("--threads", args->threads,
                  "Threads of the schur_lm solver's evaluations (0: all cores; the same bytes for any count)")
      ->check(CLI::Range(0, 256));
  sub->callback([args] {
    FullBaStageInputs in;
    in.run_dir = args->run;
    in.force = args->force;
    in.threads = args->threads;
    if (!args->variant.empty()) {
      const Variant variant = LoadVariant(args->variant);
      in.options = variant.full_ba;
      in.eval = variant.eval;  // the before/after figures compared as `vismap run` compares
      in.eval_json = variant.eval_json;
    }
    const FullBaStageResult r = RunFullBaStage(in);
    std::printf("%s %s\n", r.skipped ? "up to date:" : "wrote", r.dir.c_str());
  });
}

CommandRegistrar registrar("ba", Register);

}  // namespace
}  // namespace vismap::app
