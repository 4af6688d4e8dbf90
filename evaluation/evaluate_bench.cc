// Evaluator throughput: 1,000,000 ground-truth samples against 100,000 estimates (issue 2).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "evaluation/evaluate.h"
#include "evaluation/test_util.h"
#include "evaluation/trajectory_io.h"

namespace vismap {
namespace {

const Trajectory& Gt() {
  static const Trajectory t = testing::PlanarPath(1000000, 500.0);  // 2,000 s at 500 Hz
  return t;
}
const Trajectory& Est() {
  static const Trajectory t = [] {
    Trajectory e = testing::PlanarPath(100000, 50.0);  // same span at 50 Hz
    for (auto& s : e.samples) s.position.x() += 0.01;
    return e;
  }();
  return t;
}

void BM_Evaluate_1M_gt_100k_est(benchmark::State& state) {
  EvaluateOptions o;
  o.align = static_cast<AlignmentMode>(state.range(0));
  o.rpe_lengths = {100, 200, 400, 800};
  Gt();  // built outside the timed loop
  Est();
  for (auto _ : state) {
    const EvaluationResult r = Evaluate(Est(), Gt(), o);
    benchmark::DoNotOptimize(r.ate.mean);
  }
  state.counters["gt_samples_per_s"] = benchmark::Counter(1e6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Evaluate_1M_gt_100k_est)->Arg(static_cast<int>(AlignmentMode::kSe2))
    ->Arg(static_cast<int>(AlignmentMode::kSim3))->Unit(benchmark::kMillisecond);

// Parsing: a 1,000,000-line Rawseeds ground-truth file.
void BM_ReadRawseeds_1M(benchmark::State& state) {
  const std::string path = (std::filesystem::temp_directory_path() / "vismap_bench_gt.csv").string();
  if (!std::filesystem::exists(path)) {
    std::string text;
    char line[128];
    for (const auto& s : Gt().samples) {
      std::snprintf(line, sizeof(line), "%.6f, %.6f, %.6f, %.6f\n", s.t, s.position.x(), s.position.y(), s.heading);
      text += line;
    }
    FILE* f = std::fopen(path.c_str(), "w");
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  for (auto _ : state) {
    const Trajectory t = ReadTrajectory(path, {"rawseeds", "", 10.0});
    benchmark::DoNotOptimize(t.samples.data());
  }
}
BENCHMARK(BM_ReadRawseeds_1M)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vismap

BENCHMARK_MAIN();
