// Rendering speed of the synthetic generator (docs/datasets.md): one camera image, and a
// stereo pair with the two cameras on two threads as `vismap synth` renders them.
#include <benchmark/benchmark.h>

#include <thread>

#include "datasets/synth/synth.h"

namespace vismap::synth {
namespace {

const Scene& TinyScene() {
  static const Scene scene = [] {
    SynthConfig config = PresetConfig("tiny");
    return BuildScene(config);
  }();
  return scene;
}

void BM_RenderOneCamera640x480(benchmark::State& state) {
  const Scene& scene = TinyScene();
  const CameraRays rays(scene.calibration.left);
  RenderOptions options;
  RenderScratch scratch;
  int k = 0;
  for (auto _ : state) {
    const double t = (k++ % 280) / 7.5;
    benchmark::DoNotOptimize(Render(*scene.world, rays, WorldFromLeft(scene, t), options, &scratch));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderOneCamera640x480)->Unit(benchmark::kMillisecond);

void BM_RenderStereoPairTwoThreads640x480(benchmark::State& state) {
  const Scene& scene = TinyScene();
  const CameraRays left_rays(scene.calibration.left), right_rays(scene.calibration.right);
  const Rigid3d left_from_right = scene.calibration.right_from_left.Inverse();
  RenderOptions options;
  RenderScratch left_scratch, right_scratch;
  int k = 0;
  for (auto _ : state) {
    const double t = (k++ % 280) / 7.5;
    const Rigid3d world_from_left = WorldFromLeft(scene, t);
    cv::Mat right;
    std::thread worker([&] {
      right = Render(*scene.world, right_rays, world_from_left * left_from_right, options, &right_scratch);
    });
    cv::Mat left = Render(*scene.world, left_rays, world_from_left, options, &left_scratch);
    worker.join();
    benchmark::DoNotOptimize(left);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderStereoPairTwoThreads640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BuildSceneTiny(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(BuildScene(PresetConfig("tiny")));
}
BENCHMARK(BM_BuildSceneTiny)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vismap::synth

BENCHMARK_MAIN();
