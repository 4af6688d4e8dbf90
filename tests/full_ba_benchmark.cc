// Full-loop BA at the thesis's size (§6.8: the Rawseeds loop, 802 cameras, 23,000 map points,
// 230,000 measurements, ~4 h): a generated loop (pipeline/loop/drifted_loop.h) with the drift
// of a tracked loop (see ThesisSize), duplicates merged,
// then
//   BM_PoseGraphThenFullBa: the `ba` stage's path, pose graph then least-squares BA;
//   BM_FullBaFromDrift:     the thesis's path, least-squares BA from the drifted map.
// (ITERATIVE_SCHUR with the Schur-Jacobi preconditioner measured 63 s CPU for the first, 13x
// SPARSE_SCHUR's 4.9 s, side by side under load: not used.)
// Counters: cameras, points, observations, BA iterations, final cost (1/2 sum of squared
// pixels), the mean keyframe position error after [m]. Times are wall times of one run.
#include <benchmark/benchmark.h>

#include <string>

#include "pipeline/loop/drifted_loop.h"
#include "pipeline/loop/duplicate_merge.h"
#include "pipeline/loop/full_ba.h"
#include "pipeline/loop/pose_graph.h"

namespace vismap::loop {
namespace {

testing::DriftedLoopOptions ThesisSize() {
  testing::DriftedLoopOptions o;
  o.keyframes = 802;
  o.points = 23000;
  o.track_keyframes = 5;
  // 0.003 deg of yaw and 0.5 % of length a step: the last keyframe a few metres off, as a
  // tracked 320 m loop before correction.
  o.yaw_bias_rad = 0.00005;
  o.forward_bias = 0.005;
  return o;
}

void Run(benchmark::State& state, bool pose_graph, const std::string& solver, int threads) {
  FullBaOptions ba_options;
  ba_options.linear_solver = solver;
  const testing::DriftedLoopOptions o = ThesisSize();
  for (auto _ : state) {
    state.PauseTiming();
    testing::DriftedLoop s;
    testing::MakeDriftedLoop(o, &s);
    MergeLoopDuplicates(s.loop, DuplicateMergeOptions(), &s.map);
    double mean_before = 0, last_before = 0;
    testing::KeyframeErrors(s, &mean_before, &last_before);
    state.ResumeTiming();
    if (pose_graph) InitializeByPoseGraph({s.loop}, PoseGraphOptions(), &s.map);
    const frontend::LocalBaSummary ba = RunFullBundleAdjustment(ba_options, {}, &s.map, threads);
    state.PauseTiming();
    double mean_after = 0, last_after = 0;
    testing::KeyframeErrors(s, &mean_after, &last_after);
    state.counters["cameras"] = static_cast<double>(s.map.keyframes().size());
    state.counters["points"] = ba.points;
    state.counters["observations"] = ba.observations;
    state.counters["iterations"] = ba.iterations;
    state.counters["final_cost"] = ba.final_cost;
    state.counters["final_rms_px"] = ba.final_rms_px;
    state.counters["last_err_before_m"] = last_before;
    state.counters["mean_err_after_m"] = mean_after;
    state.counters["last_err_after_m"] = last_after;
    state.ResumeTiming();
  }
}

// Each path with Ceres's SPARSE_SCHUR (one thread) and our schur_lm (its reduced system sparse
// on CHOLMOD) on one and two threads; wall time, since schur_lm's evaluations run on the threads.
struct Case {
  const char* name;
  bool pose_graph;
  const char* solver;
  int threads;
};
constexpr Case kCases[] = {
    {"BM_PoseGraphThenFullBa/ceres_sparse_schur", true, "sparse_schur", 1},
    {"BM_PoseGraphThenFullBa/schur_lm_1_thread", true, "schur_lm", 1},
    {"BM_PoseGraphThenFullBa/schur_lm_2_threads", true, "schur_lm", 2},
    {"BM_FullBaFromDrift/ceres_sparse_schur", false, "sparse_schur", 1},
    {"BM_FullBaFromDrift/schur_lm_2_threads", false, "schur_lm", 2},
};
const bool kRegistered = [] {
  for (const Case& c : kCases) {
    benchmark::RegisterBenchmark(
        c.name, [c](benchmark::State& state) { Run(state, c.pose_graph, c.solver, c.threads); })
        ->Iterations(1)
        ->UseRealTime()
        ->Unit(benchmark::kSecond);
  }
  return true;
}();

}  // namespace
}  // namespace vismap::loop

BENCHMARK_MAIN();
