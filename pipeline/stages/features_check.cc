#include "pipeline/stages/features_check.h"

#include "pipeline/core/errors.h"
#include "pipeline/core/hash.h"
#include "pipeline/stages/features_stage.h"

namespace vismap::stages {

std::string FirstDifference(const Json& a, const Json& b, const std::string& prefix) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
      if (!b.contains(it.key())) return key + ": " + it.value().dump() + " vs (absent)";
      const std::string d = FirstDifference(it.value(), b[it.key()], key);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key()))
        return (prefix.empty() ? it.key() : prefix + "." + it.key()) + ": (absent) vs " + it.value().dump();
    return "";
  }
  if (a == b) return "";
  return (prefix.empty() ? std::string("value") : prefix) + ": " + a.dump() + " vs " + b.dump();
}

Manifest CheckFeaturesFor(const std::string& features_dir, const TrackStageInputs& track,
                          const StereoDataset& dataset, int frames) {
  const std::string path = features_dir + "/manifest.json";
  const Manifest m = ReadManifest(features_dir, "features", kFeaturesManifestVersion);
  const std::string fix =
      " (rerun `vismap features` with this variant, or `vismap run`, or remove " + features_dir + ")";
  const Json wanted = track.variant.features.ToJson();
  if (m.config_hash != HashHex(wanted.dump())) {
    const std::string what = m.extra.contains("config") ? FirstDifference(m.extra["config"], wanted) : "";
    ThrowInputError(path, 0,
                    "features made with other options than variant '" + track.variant.name + "'" +
                        (what.empty() ? "" : " (" + what + ", features vs variant)") + fix);
  }
  const auto count = m.counts.find("frames");
  const int have = count == m.counts.end() ? 0 : static_cast<int>(count->second);
  if (have < frames)
    ThrowInputError(path, 0,
                    "holds features of " + std::to_string(have) + " frames, the track stage needs " +
                        std::to_string(frames) + fix);
  const auto inputs = m.input_hashes.find("dataset");
  if (inputs == m.input_hashes.end() ||
      inputs->second != FeaturesInputsHash(track.dataset_descriptor, track.segment, dataset, have))
    ThrowInputError(path, 0, "features made from another descriptor, segment or other images" + fix);
  return m;
}

}  // namespace vismap::stages
