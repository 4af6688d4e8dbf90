#include "pipeline/loop/loop_options.h"

namespace vismap::loop {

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
  f.Finish();
  std::string error;
  if (!o.Check(&error)) f.Fail("", error);
  return o;
}

Json LoopClosingOptions::ToJson() const {
  return {{"enabled", enabled},
          {"vocabulary", {{"source", vocabulary_source}, {"file", vocabulary_file}, {"tree", tree.ToJson()}}},
          {"detector", detector.ToJson()},
          {"ground_truth", {{"max_distance_m", true_max_distance_m}, {"max_angle_deg", true_max_angle_deg}}}};
}

}  // namespace vismap::loop
