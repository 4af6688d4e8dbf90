// vismap run: features -> track -> eval for one dataset and variant (pipeline/stages/run_stage.h).
#include <cstdio>
#include <memory>

#include "pipeline/app/commands.h"
#include "pipeline/core/log.h"
#include "pipeline/core/output_folder.h"
#include "pipeline/stages/run_stage.h"

namespace vismap::app {
namespace {

void Register(CLI::App& app) {
  auto in = std::make_shared<RunInputs>();
  CLI::App* sub =
      app.add_subcommand("run", "Run features -> track -> eval for one dataset and variant (resumable)");
  sub->footer(
      "Writes: in RUN/ each stage's folder (see its --help), skipping stages whose manifests match:\n"
      "  features/                        vismap features\n"
      "  keyframes/, local_ba/            vismap track (local_ba/trajectory_frames.tum: the trajectory)\n"
      "  loop_candidates/, full_ba/       vismap loops, vismap ba (when the variant enables them)\n"
      "  eval/                            vismap eval of the last trajectory_frames.tum\n"
      "  run.json                         status Done/Failed, the stages run or skipped, the error");
  sub->add_option("--dataset", in->dataset_descriptor, "Dataset descriptor JSON")->required();
  sub->add_option("--segment", in->segment, "Named segment of the descriptor");
  sub->add_option("--variant", in->variant_path, "Variant file (pipeline/variants/*.json)")->required();
  sub->add_option("--out", in->out_dir, "Run folder")->required();
  sub->add_option("--align", in->align, "Evaluation alignment: se2 | se3 | sim3 | none (default by dataset)");
  sub->add_option("--max-frames", in->max_frames, "Only the first N frames (features, track and eval)")
      ->check(CLI::Range(1, 1 << 30));
  sub->add_option("--threads", in->threads,
                  "Features stage workers (0: all cores; the result is the same for any count)")
      ->check(CLI::Range(0, 256));
  sub->add_flag("--force", in->force, "Recompute stages whose manifests match");
  auto overwrite = std::make_shared<bool>(false);
  sub->add_flag("--overwrite", *overwrite, "Write into --out even when it is not a vismap run folder");
  sub->callback([in, overwrite] {
    ClaimOutputFolder({in->out_dir, "run", *overwrite, {in->dataset_descriptor, in->variant_path}});
    const Json m = RunPipeline(*in);
    if (GetVerbosity() == Verbosity::kQuiet) return;
    if (m.is_null()) {
      std::printf("done (no ground truth): %s\n", in->out_dir.c_str());
      return;
    }
    std::printf("ATE mean %.4f  std %.4f  rmse %.4f  [m]  length gt %.2f  est %.2f  [m]  scale %.5f\n",
                m["ate"]["mean"].get<double>(), m["ate"]["std"].get<double>(), m["ate"]["rmse"].get<double>(),
                m["length"]["gt"].get<double>(), m["length"]["est"].get<double>(),
                m["alignment"]["scale"].get<double>());
    std::printf("wrote %s/eval/metrics.json\n", in->out_dir.c_str());
  });
}

CommandRegistrar registrar("run", Register);

}  // namespace
}  // namespace vismap::app
