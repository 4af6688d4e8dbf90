#include "pipeline/loop/full_ba.h"

namespace vismap::loop {

frontend::LocalBaOptions FullBaOptions::ToAdjusterOptions() const {
  frontend::LocalBaOptions o;
  o.max_iterations = max_iterations;
  o.robust_rounds = 1;
  o.robust = robust;
  o.remove_outliers = remove_outliers;
  o.linear_solver = linear_solver;
  o.function_tolerance = function_tolerance;
  return o;
}

bool FullBaOptions::Check(std::string* error) const {
  if (max_iterations < 1) {
    *error = "full BA: max_iterations must be >= 1";
    return false;
  }
  return ToAdjusterOptions().Check(error);
}

frontend::LocalBaConfig SelectWholeMap(const frontend::Map& map) {
  frontend::LocalBaConfig config;
  for (const auto& [id, kf] : map.keyframes()) config.free_keyframes.insert(id);
  for (const auto& [id, p] : map.points()) config.points.insert(id);
  if (!config.free_keyframes.empty()) {
    config.fixed_keyframes.insert(*config.free_keyframes.begin());
    config.free_keyframes.erase(config.free_keyframes.begin());
  }
  return config;
}

frontend::LocalBaSummary RunFullBundleAdjustment(const FullBaOptions& options,
                                                 const std::vector<frontend::RelativePoseFactor>& factors,
                                                 frontend::Map* map, int threads) {
  frontend::LocalBaConfig config = SelectWholeMap(*map);
  config.relative_pose_factors = factors;
  return frontend::RunLocalBundleAdjustment(config, options.ToAdjusterOptions(), map, threads);
}

}  // namespace vismap::loop
