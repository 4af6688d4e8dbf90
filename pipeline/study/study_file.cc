#include "pipeline/study/study_file.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "datasets/synth/presets.h"
#include "pipeline/core/errors.h"
#include "pipeline/stages/variant.h"

namespace vismap::study {

namespace fs = std::filesystem;

namespace {

// A path of the study file, relative to the study file's folder; absolute and normalized.
std::string Resolve(const std::string& study_dir, const std::string& path) {
  const fs::path p(path);
  return (p.is_absolute() ? p : fs::path(study_dir) / p).lexically_normal().string();
}

// Names become folder names: letters, digits, '-', '_', '.' only, not starting with '.'.
void CheckName(const JsonFields& f, const char* key, const std::string& name) {
  if (name.empty()) f.Fail(key, "must not be empty");
  if (name[0] == '.') f.Fail(key, "must not start with '.'");
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
                    c == '_' || c == '.';
    if (!ok) f.Fail(key, "'" + name + "': only letters, digits, '-', '_' and '.' (it names folders)");
  }
  if (name.find("__") != std::string::npos) f.Fail(key, "'" + name + "': '__' separates the parts of a run id");
}

std::vector<uint64_t> ReadSeeds(JsonFields& f, const char* key) {
  std::vector<uint64_t> seeds;
  if (!f.Has(key)) return seeds;
  std::vector<double> numbers;
  f.Read(key, &numbers);
  std::set<uint64_t> seen;
  for (double s : numbers) {
    // Seeds are `vismap synth --seed` values: whole numbers from 0 to 2^53.
    if (!(s >= 0 && s <= 9007199254740992.0) || s != static_cast<double>(static_cast<uint64_t>(s)))
      f.Fail(key, "a seed must be a whole number >= 0, got " + Json(s).dump());
    if (!seen.insert(static_cast<uint64_t>(s)).second) f.Fail(key, "seed " + Json(s).dump() + " is listed twice");
    seeds.push_back(static_cast<uint64_t>(s));
  }
  if (seeds.empty()) f.Fail(key, "must list at least one seed");
  return seeds;
}

StudyDataset ReadDataset(const Json& entry, const std::string& source, const std::string& prefix,
                         const std::string& study_dir, const std::vector<uint64_t>& study_seeds) {
  JsonFields f(entry, source, prefix);
  StudyDataset d;
  f.Read("preset", &d.preset);
  std::string descriptor;
  f.Read("descriptor", &descriptor);
  f.Read("segment", &d.segment);
  f.Read("max_frames", &d.max_frames);
  f.Read("name", &d.name);
  std::string comment;
  f.Read("comment", &comment);
  std::vector<uint64_t> seeds = ReadSeeds(f, "seeds");
  f.Read("variants", &d.variants);
  f.Finish();
  if (d.preset.empty() == descriptor.empty()) f.Fail("preset", "give either \"preset\" or \"descriptor\"");
  if (d.max_frames < 0) f.Fail("max_frames", "must be >= 0 (0 = all frames)");
  if (!d.preset.empty()) {
    std::string names;
    bool known = false;
    for (const std::string& n : synth::PresetNames()) {
      known = known || n == d.preset;
      names += (names.empty() ? "" : ", ") + n;
    }
    if (!known) f.Fail("preset", "unknown preset '" + d.preset + "' (" + names + ")");
    if (!d.segment.empty()) f.Fail("segment", "a rendered preset has no segments");
    d.seeds = seeds.empty() ? study_seeds : seeds;
    if (d.seeds.empty()) f.Fail("seeds", "a preset needs seeds (here or in the study's \"seeds\")");
    if (d.name.empty()) d.name = d.preset;
  } else {
    if (!seeds.empty()) f.Fail("seeds", "a descriptor dataset has no seeds (seeds render presets)");
    d.descriptor = Resolve(study_dir, descriptor);
    if (!fs::is_regular_file(d.descriptor)) f.Fail("descriptor", d.descriptor + ": no such file");
    if (d.name.empty()) d.name = fs::path(d.descriptor).stem().string() + (d.segment.empty() ? "" : "." + d.segment);
  }
  CheckName(f, "name", d.name);
  return d;
}

}  // namespace

StudyFile LoadStudy(const std::string& path, const std::string& out_override) {
  const Json j = ReadJsonFile(path);
  StudyFile s;
  s.path = fs::absolute(path).lexically_normal().string();
  const std::string dir = fs::path(s.path).parent_path().string();
  JsonFields f(j, path);
  f.Read("name", &s.name);
  std::string comment, out, peers;
  f.Read("comment", &comment);
  f.Read("out", &out);
  f.Read("peers", &peers);
  f.Read("threads", &s.threads);
  const std::vector<uint64_t> seeds = ReadSeeds(f, "seeds");
  std::vector<std::string> variants;
  f.Read("variants", &variants);
  f.IsNull("datasets");  // marks the keys as known; the arrays are read below
  f.IsNull("overrides");
  f.Finish();
  if (s.name.empty()) s.name = fs::path(s.path).stem().string();
  CheckName(f, "name", s.name);
  if (out.empty() && out_override.empty()) f.Fail("out", "missing: the folder of the study's runs");
  s.out_dir = out_override.empty() ? Resolve(dir, out) : fs::absolute(out_override).lexically_normal().string();
  if (!peers.empty()) {
    s.peers = Resolve(dir, peers);
    if (!fs::is_regular_file(s.peers)) f.Fail("peers", s.peers + ": no such file");
  }
  if (s.threads < 1 || s.threads > 256) f.Fail("threads", "must be in 1..256");
  if (variants.empty()) f.Fail("variants", "must list at least one variant file");
  std::set<std::string> stems;
  for (const std::string& v : variants) {
    const std::string abs = Resolve(dir, v);
    if (!fs::is_regular_file(abs)) f.Fail("variants", abs + ": no such file");
    if (!stems.insert(fs::path(abs).stem().string()).second)
      f.Fail("variants", "two variant files named " + fs::path(abs).stem().string() + " (the stem names the run)");
    s.variants.push_back(abs);
  }
  const Json& datasets = j["datasets"];
  if (!datasets.is_array() || datasets.empty()) f.Fail("datasets", "must be a non-empty array of objects");
  for (size_t i = 0; i < datasets.size(); ++i) {
    const std::string prefix = "datasets[" + std::to_string(i) + "]";
    s.datasets.push_back(ReadDataset(datasets[i], path, prefix, dir, seeds));
    for (const std::string& stem : s.datasets.back().variants) {
      if (!stems.count(stem))
        ThrowInputError(path, 0, "key '" + prefix + ".variants': '" + stem + "' is not the stem of a study variant");
    }
  }
  if (j.contains("overrides")) {
    const Json& overrides = j["overrides"];
    if (!overrides.is_array() || overrides.empty()) f.Fail("overrides", "must be a non-empty array of objects");
    std::set<std::string> ids;
    for (size_t i = 0; i < overrides.size(); ++i) {
      JsonFields o(overrides[i], path, "overrides[" + std::to_string(i) + "]");
      StudyOverride ov;
      o.Read("id", &ov.id);
      o.Read("comment", &comment);
      o.Object("options");  // checks that it is an object
      o.Finish();
      CheckName(o, "id", ov.id);
      if (!ids.insert(ov.id).second) o.Fail("id", "'" + ov.id + "' is listed twice");
      if (overrides[i].contains("options")) ov.options = overrides[i]["options"];
      s.overrides.push_back(ov);
    }
  } else {
    s.overrides.push_back(StudyOverride());
  }
  return s;
}

std::vector<StudyRun> PlanRuns(const StudyFile& study) {
  std::vector<StudyRun> runs;
  std::map<std::string, Json> variant_json;  // each variant file parsed once
  for (const std::string& v : study.variants) variant_json[v] = ReadJsonFile(v);
  std::set<std::string> ids;
  for (const StudyDataset& d : study.datasets) {
    std::vector<std::optional<uint64_t>> seeds;
    if (d.preset.empty()) seeds.push_back(std::nullopt);
    for (uint64_t s : d.seeds) seeds.push_back(s);
    for (const std::optional<uint64_t>& seed : seeds) {
      for (const std::string& v : study.variants) {
        const std::string stem = fs::path(v).stem().string();
        if (!d.variants.empty() && std::find(d.variants.begin(), d.variants.end(), stem) == d.variants.end()) continue;
        for (const StudyOverride& o : study.overrides) {
          StudyRun r;
          r.dataset = &d;
          r.seed = seed;
          r.variant_path = v;
          r.variant_stem = fs::path(v).stem().string();
          r.override_ = &o;
          const std::string data = seed ? d.name + "_s" + std::to_string(*seed) : d.name;
          r.id = data + "__" + r.variant_stem + (o.id.empty() ? "" : "__" + o.id);
          if (!ids.insert(r.id).second)
            ThrowInputError(study.path, 0, "two runs with the id " + r.id + ": give the datasets distinct \"name\"s");
          r.effective_variant = MergeJson(variant_json[v], o.options);
          // The merged variant must be one `vismap run` accepts: checked now, not mid-study.
          VariantFromJson(r.effective_variant,
                          study.path + (o.id.empty() ? "" : ": override '" + o.id + "'") + " on " + v);
          if (seed) {
            r.data_dir = study.out_dir + "/data/" + d.preset + "_s" + std::to_string(*seed) +
                         (d.max_frames > 0 ? "_" + std::to_string(d.max_frames) + "f" : "");
            r.descriptor = r.data_dir + "/dataset.json";
          } else {
            r.descriptor = d.descriptor;
          }
          r.run_dir = study.out_dir + "/runs/" + r.id;
          r.config_path = study.out_dir + "/configs/" + r.id + ".json";
          r.log_path = study.out_dir + "/logs/" + r.id + ".log";
          r.status_path = study.out_dir + "/status/" + r.id + ".json";
          runs.push_back(std::move(r));
        }
      }
    }
  }
  return runs;
}

std::vector<const StudyRun*> SelectRuns(const std::vector<StudyRun>& runs, const std::vector<std::string>& only) {
  std::vector<const StudyRun*> selected;
  for (const StudyRun& r : runs) {
    bool wanted = only.empty();
    for (const std::string& id : only) wanted = wanted || id == r.id;
    if (wanted) selected.push_back(&r);
  }
  for (const std::string& id : only) {
    bool known = false;
    for (const StudyRun& r : runs) known = known || r.id == id;
    if (!known) ThrowInputError("--only", 0, "no run '" + id + "' in the study (vismap study plan lists them)");
  }
  return selected;
}

Json FrozenRunJson(const StudyFile& study, const StudyRun& run) {
  const StudyDataset& d = *run.dataset;
  Json j;
  j["id"] = run.id;
  j["study"] = study.name;
  j["study_file"] = study.path;
  j["dataset"] = {{"name", d.name},
                  {"preset", d.preset.empty() ? Json() : Json(d.preset)},
                  {"seed", run.seed ? Json(*run.seed) : Json()},
                  {"descriptor", run.descriptor},
                  {"segment", d.segment},
                  {"max_frames", d.max_frames}};
  j["variant"] = {{"name", run.variant_stem}, {"file", run.variant_path}};
  j["override"] = {{"id", run.override_->id}, {"options", run.override_->options}};
  j["threads"] = study.threads;
  j["effective_variant"] = run.effective_variant;
  return j;
}

}  // namespace vismap::study
