// Front-end speed: tracking of one frame (association + pose refinement, corners given) and
// local BA of a 10-keyframe window, on the KITTI slice when present, else skipped.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "datasets/dataset.h"
#include "pipeline/features/frame_features.h"
#include "pipeline/frontend/local_ba.h"
#include "pipeline/frontend/tracker.h"
#include "pipeline/stages/variant.h"

namespace vismap {
namespace {

std::string SliceDescriptor() {
  return std::string(VISMAP_SOURCE_DIR) + "/datasets/descriptors/kitti_01_slice.json";
}

struct Prepared {
  std::vector<frontend::StereoFrame> frames;
  Variant variant;
  std::unique_ptr<frontend::Tracker> tracker;  // after the first `warmup` frames
};

// Loads the first n frames with corners, and a tracker that has processed the first n - 1.
bool Prepare(int n, Prepared* p) {
  try {
    const auto dataset = OpenDataset(SliceDescriptor());
    p->variant = LoadVariant(std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json");
    for (int i = 0; i < n; ++i) {
      frontend::StereoFrame f;
      f.index = dataset->frames()[i].index;
      f.timestamp = dataset->frames()[i].timestamp;
      dataset->LoadFrame(i, &f.image[0], &f.image[1]);
      // As the features stage hands them over: corners, and their SURF descriptors when the
      // variant has the features stage compute them.
      for (int s = 0; s < 2; ++s) {
        f.corners[s] = features::DetectCorners(f.image[s], p->variant.features.corners);
        if (p->variant.features.corner_surf_scale > 0)
          f.corner_descriptors[s] =
              features::DescribeCornersWithSurf(f.image[s], f.corners[s], p->variant.features.corner_surf_scale);
      }
      f.corner_surf_scale = p->variant.features.corner_surf_scale;
      p->frames.push_back(std::move(f));
    }
    frontend::StereoRig rig{dataset->calibration().left, dataset->calibration().right,
                            dataset->calibration().right_from_left};
    p->tracker = std::make_unique<frontend::Tracker>(rig, p->variant.track);
    for (int i = 0; i + 1 < n; ++i) p->tracker->ProcessFrame(p->frames[i]);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// One frame's localization (prediction, both association passes, both refinements) after an
// 11-frame map; map building and BA of that frame, if any, are excluded (manual time).
void BM_TrackFrame(benchmark::State& state) {
  Prepared p;
  if (!Prepare(12, &p)) {
    state.SkipWithError("KITTI slice not found (set VISMAP_DATA)");
    return;
  }
  int inliers = 0;
  double predict = 0, associate = 0, refine = 0;
  for (auto _ : state) {
    frontend::Tracker copy = *p.tracker;
    const frontend::FrameResult& r = copy.ProcessFrame(p.frames.back());
    inliers = r.inliers;
    predict += r.time.predict;
    associate += r.time.associate;
    refine += r.time.refine;
    state.SetIterationTime(r.time.predict + r.time.associate + r.time.refine);
  }
  state.counters["inliers"] = inliers;
  const double n = static_cast<double>(state.iterations());
  state.counters["predict_ms"] = 1e3 * predict / n;
  state.counters["associate_ms"] = 1e3 * associate / n;
  state.counters["refine_ms"] = 1e3 * refine / n;
}
BENCHMARK(BM_TrackFrame)->Unit(benchmark::kMillisecond)->Iterations(10)->UseManualTime();

// Local BA of the window with `solver` (LocalBaOptions::linear_solver): "schur_lm" (ours, the
// default) and Ceres's "dense_schur" side by side, interleaved in one run.
void BM_LocalBaWindow(benchmark::State& state, const std::string& solver, int threads) {
  Prepared p;
  if (!Prepare(12, &p)) {
    state.SkipWithError("KITTI slice not found (set VISMAP_DATA)");
    return;
  }
  const frontend::LocalBaConfig config = frontend::SelectLocalWindow(p.tracker->map(), 10);
  frontend::LocalBaSummary s;
  frontend::Map map = p.tracker->map();
  frontend::LocalBaOptions options = p.variant.track.local_ba;
  options.linear_solver = solver;
  for (auto _ : state) {
    state.PauseTiming();
    map = p.tracker->map();
    state.ResumeTiming();
    s = frontend::RunLocalBundleAdjustment(config, options, &map, threads);
  }
  state.counters["observations"] = s.observations;
  state.counters["free_keyframes"] = static_cast<double>(config.free_keyframes.size());
  state.counters["iterations"] = s.iterations;
  state.counters["final_rms_px"] = s.final_rms_px;
  state.counters["final_cost"] = s.final_cost;
}
BENCHMARK_CAPTURE(BM_LocalBaWindow, schur_lm, std::string("schur_lm"), 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
// The same with the per-term evaluations on two threads (same bytes; `vismap run` passes --threads).
BENCHMARK_CAPTURE(BM_LocalBaWindow, schur_lm_2_threads, std::string("schur_lm"), 2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(BM_LocalBaWindow, ceres_dense_schur, std::string("dense_schur"), 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

}  // namespace
}  // namespace vismap

BENCHMARK_MAIN();
