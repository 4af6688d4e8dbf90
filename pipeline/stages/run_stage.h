// `vismap run`: one dataset and one variant through features -> track [-> loops] -> eval,
// resumably (loops when the variant's "loops" object is enabled: RUN/loop_candidates/).
// Leaves DIR/features/, DIR/keyframes/, DIR/local_ba/, DIR/eval/metrics.json (the evaluator's keys) and
// DIR/run.json (status "Done" or "Failed", the stages run or skipped, the variant). The track
// stage is skipped when its manifests match; eval is cheap and always rerun.
//
// Evaluation (pipeline/stages/run_eval_options.h): the dataset's ground-truth format; without a
// variant "eval" object, sim3 for 3-D ground truth (KITTI, TUM), se2 with the plane fit of §6.1
// for planar ground truth (Rawseeds and the synthetic presets); the robot centre compared with a
// robot ground truth (the estimate composed with left_from_robot), unless "frame": "camera".
#pragma once

#include <string>

#include "pipeline/core/config.h"

namespace vismap {

struct RunInputs {
  std::string dataset_descriptor;
  std::string segment;
  std::string variant_path;
  std::string out_dir;
  std::string align;  // overrides the evaluation alignment when not empty
  bool force = false;
  int max_frames = 0;
  int threads = 0;  // features stage workers (0: all cores); recorded in features/manifest.json
};

// Returns metrics.json's content (empty when the dataset has no ground truth).
Json RunPipeline(const RunInputs& inputs);

}  // namespace vismap
