#include "pipeline/loop/relocalization_options.h"

namespace vismap::loop {

bool TrackRelocalizationOptions::Check(std::string* error) const {
  if (vocabulary_source != "train" && vocabulary_source != "file") {
    *error = "vocabulary.source must be 'train' or 'file'";
  } else if (vocabulary_source == "file" && vocabulary_file.empty()) {
    *error = "vocabulary.file is required when vocabulary.source is 'file'";
  } else if (!(retrain_growth > 1.0)) {
    *error = "vocabulary.retrain_growth must be > 1";
  } else if (relocalizer.candidates < 1) {
    *error = "candidates must be >= 1";
  } else if (!tree.Check(error)) {
    *error = "vocabulary.tree: " + *error;
  } else if (!relocalizer.verification.Check(error)) {
    *error = "verification: " + *error;
  } else {
    return true;
  }
  return false;
}

TrackRelocalizationOptions TrackRelocalizationOptions::FromJson(JsonFields f) {
  TrackRelocalizationOptions o;
  std::string comment;
  f.Read("comment", &comment);
  f.Read("enabled", &o.enabled);
  JsonFields v = f.Object("vocabulary");
  v.ReadChoice("source", {"train", "file"}, &o.vocabulary_source);
  v.Read("file", &o.vocabulary_file);
  v.Read("retrain_growth", &o.retrain_growth);
  o.tree = VocabularyOptions::FromJson(v.Object("tree"));
  v.Finish();
  f.Read("candidates", &o.relocalizer.candidates);
  o.relocalizer.verification = VerificationOptions::FromJson(f.Object("verification"));
  f.Finish();
  std::string error;
  if (!o.Check(&error)) f.Fail("", error);
  return o;
}

Json TrackRelocalizationOptions::ToJson() const {
  return {{"enabled", enabled},
          {"vocabulary",
           {{"source", vocabulary_source},
            {"file", vocabulary_file},
            {"retrain_growth", retrain_growth},
            {"tree", tree.ToJson()}}},
          {"candidates", relocalizer.candidates},
          {"verification", relocalizer.verification.ToJson()}};
}

}  // namespace vismap::loop
