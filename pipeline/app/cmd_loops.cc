// vismap loops: loop detection over a finished run (pipeline/stages/loops_stage.h), rerunnable
// with other options without re-tracking.
#include <cstdio>
#include <memory>

#include "pipeline/app/commands.h"
#include "pipeline/core/errors.h"
#include "pipeline/stages/loops_stage.h"
#include "pipeline/stages/variant.h"

namespace vismap::app {
namespace {

struct LoopsArgs {
  std::string run, variant = "pipeline/variants/surf_ptam_loops.json", vocabulary;
  bool force = false;
  int threads = 0;
};

void Register(CLI::App& app) {
  auto args = std::make_shared<LoopsArgs>();
  CLI::App* sub =
      app.add_subcommand("loops", "Detect loops in a finished run: RUN/loop_candidates/ (resumable)");
  sub->footer(
      "Writes: RUN/loop_candidates/ (replaced as a whole):\n"
      "  loops.json         the accepted loops: the ba stage's input\n"
      "  candidates.csv     per keyframe its most similar keyframes, verification, K_B verdict\n"
      "  nn_matrix.png      the nearest-neighbour matrix (Fig. 5.7)\n"
      "  ground_truth.json  precision / recall (when the dataset has ground truth)\n"
      "  vocabulary.bin     the tree trained on the run's keyframes (vocabulary source 'train')\n"
      "  manifest.json      counts, timings");
  sub->add_option("--run", args->run, "Run folder with local_ba/")->required();
  sub->add_option(
      "--variant", args->variant,
      "Variant whose \"loops\" object sets the options (default pipeline/variants/surf_ptam_loops.json)");
  sub->add_option("--vocabulary", args->vocabulary,
                  "Vocabulary file (overrides the variant's vocabulary source)");
  sub->add_option("--threads", args->threads,
                  "Threads for verifying loop candidates (0: all cores; same bytes)")
      ->check(CLI::Range(0, 256));
  sub->add_flag("--force", args->force, "Recompute even when the manifest matches");
  sub->callback([args] {
    const Variant variant = LoadVariant(args->variant);
    LoopsStageInputs in;
    in.run_dir = args->run;
    in.options = variant.loops;
    in.vocabulary_file = args->vocabulary;
    in.force = args->force;
    in.threads = args->threads;
    const LoopsStageResult r = RunLoopsStage(in);
    std::printf("%s %s: %lld candidates, %lld verified, %lld accepted loops\n",
                r.skipped ? "up to date:" : "wrote", r.dir.c_str(),
                static_cast<long long>(r.counts.value("candidates", 0)),
                static_cast<long long>(r.counts.value("verified", 0)),
                static_cast<long long>(r.counts.value("accepted_loops", 0)));
    if (!r.ground_truth.is_null()) {
      std::printf("ground truth: precision %.3f  recall %.3f  true accepted %lld  false accepted %lld\n",
                  r.ground_truth["precision"].get<double>(), r.ground_truth["recall"].get<double>(),
                  static_cast<long long>(r.ground_truth["true_accepted"].get<int64_t>()),
                  static_cast<long long>(r.ground_truth["false_accepted"].get<int64_t>()));
    }
  });
}

CommandRegistrar registrar("loops", Register);

}  // namespace
}  // namespace vismap::app
