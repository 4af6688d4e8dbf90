#include "pipeline/loop/loop_options.h"

namespace vismap::loop {

bool OnlineLoopOptions::Check(std::string* error) const {
  if (first_training_keyframes < 1) {
    *error = "online.first_training_keyframes must be >= 1";
  } else if (!(retrain_growth > 1.0)) {
    *error = "online.retrain_growth must be > 1";
  } else if (correction != "pose_graph" && correction != "none") {
    *error = "online.correction must be 'pose_graph' or 'none'";
  } else if (!(map_reuse.max_angle_deg > 0.0) || map_reuse.max_angle_deg > 180.0) {
    *error = "online.map_reuse.max_angle_deg must be in (0, 180]";
  } else if (!(map_reuse.revisit_query_distance_m >= 0.0)) {
    *error = "online.map_reuse.revisit_query_distance_m must be >= 0";
  } else if (!pose_graph.Check(error)) {
    *error = "online." + *error;
  } else {
    return true;
  }
  return false;
}

Json OnlineLoopOptions::ToJson() const {
  return {{"enabled", enabled},
          {"first_training_keyframes", first_training_keyframes},
          {"retrain_growth", retrain_growth},
          {"correction", correction},
          {"pose_graph",
           {{"sigma_translation_m", pose_graph.sigma_translation_m},
            {"sigma_rotation_rad", pose_graph.sigma_rotation_rad},
            {"loop_sigma_factor", pose_graph.loop_sigma_factor},
            {"max_iterations", pose_graph.max_iterations}}},
          {"map_reuse",
           {{"max_angle_deg", map_reuse.max_angle_deg},
            {"revisit_query_distance_m", map_reuse.revisit_query_distance_m}}}};
}

bool LoopClosingOptions::Check(std::string* error) const {
  if (vocabulary_source != "train" && vocabulary_source != "file") {
    *error = "vocabulary.source must be 'train' or 'file'";
  } else if (vocabulary_source == "file" && vocabulary_file.empty()) {
    *error = "vocabulary.file is required when vocabulary.source is 'file'";
  } else if (!(true_max_distance_m > 0.0) || !(true_max_angle_deg > 0.0)) {
    *error = "ground_truth thresholds must be > 0";
  } else if (!tree.Check(error)) {
    *error = "vocabulary.tree: " + *error;
  } else if (!detector.Check(error)) {
    *error = "detector: " + *error;
  } else if (!online.Check(error)) {
  } else {
    return true;
  }
  return false;
}

LoopClosingOptions LoopClosingOptions::FromJson(JsonFields f) {
  LoopClosingOptions o;
  f.Read("enabled", &o.enabled);
  std::string comment;
  f.Read("comment", &comment);
  JsonFields v = f.Object("vocabulary");
  v.ReadChoice("source", {"train", "file"}, &o.vocabulary_source);
  v.Read("file", &o.vocabulary_file);
  o.tree = VocabularyOptions::FromJson(v.Object("tree"));
  v.Finish();
  o.detector = LoopDetectorOptions::FromJson(f.Object("detector"));
  JsonFields g = f.Object("ground_truth");
  g.Read("max_distance_m", &o.true_max_distance_m);
  g.Read("max_angle_deg", &o.true_max_angle_deg);
  g.Finish();
  JsonFields on = f.Object("online");
  on.Read("comment", &comment);
  on.Read("enabled", &o.online.enabled);
  on.Read("first_training_keyframes", &o.online.first_training_keyframes);
  on.Read("retrain_growth", &o.online.retrain_growth);
  on.ReadChoice("correction", {"pose_graph", "none"}, &o.online.correction);
  JsonFields pg = on.Object("pose_graph");
  pg.Read("sigma_translation_m", &o.online.pose_graph.sigma_translation_m);
  pg.Read("sigma_rotation_rad", &o.online.pose_graph.sigma_rotation_rad);
  pg.Read("loop_sigma_factor", &o.online.pose_graph.loop_sigma_factor);
  pg.Read("max_iterations", &o.online.pose_graph.max_iterations);
  pg.Finish();
  JsonFields reuse = on.Object("map_reuse");
  reuse.Read("max_angle_deg", &o.online.map_reuse.max_angle_deg);
  reuse.Read("revisit_query_distance_m", &o.online.map_reuse.revisit_query_distance_m);
  reuse.Finish();
  on.Finish();
  f.Finish();
  std::string error;
  if (!o.Check(&error)) f.Fail("", error);
  return o;
}

Json LoopClosingOptions::ToJson() const {
  return {{"enabled", enabled},
          {"vocabulary", {{"source", vocabulary_source}, {"file", vocabulary_file}, {"tree", tree.ToJson()}}},
          {"detector", detector.ToJson()},
          {"ground_truth", {{"max_distance_m", true_max_distance_m}, {"max_angle_deg", true_max_angle_deg}}},
          {"online", online.ToJson()}};
}

}  // namespace vismap::loop
