// A study file (docs/studies.md): datasets x variants x seeds x option overrides, each
// combination one run in its own stable folder. This file reads and checks the study and
// expands it into its runs; nothing here writes.
//
//   {"name": "ci", "out": "../runs/ci",
//    "datasets": [{"preset": "tiny", "max_frames": 40},
//                 {"descriptor": "../datasets/descriptors/kitti_01_slice.json"}],
//    "variants": ["../pipeline/variants/stereo_ptam.json"],
//    "seeds": [1, 2],
//    "overrides": [{"id": "fast30", "options": {"features": {"corners": {"fast_threshold": 30}}}}],
//    "threads": 1}
//
// Paths are relative to the study file's folder. OUT holds runs/<id>/ (the `vismap run` folder,
// with study_run.json: the frozen record), configs/<id>.json (the effective variant the run
// reads), logs/<id>.log, status/<id>.json and data/ (rendered presets). A preset dataset is rendered (`vismap synth`)
// once per seed into OUT/data/<preset>_s<seed>[_<N>f]/; a descriptor dataset has no seeds. The
// run id is <dataset>[_s<seed>]__<variant stem>[__<override id>]; its folder OUT/runs/<id>/.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/config.h"

namespace vismap::study {

struct StudyDataset {
  std::string name;        // "name", else the preset, else the descriptor's file stem
  std::string preset;      // a `vismap synth` preset ("" for a descriptor)
  std::string descriptor;  // absolute path ("" for a preset)
  std::string segment;     // the descriptor's named segment ("" = its default)
  int max_frames = 0;      // > 0: only the first N frames (a preset is rendered with N frames)
  std::vector<uint64_t> seeds;  // presets only: the study's "seeds" unless the entry has its own
  std::vector<std::string> variants;  // stems of the study's variants to run on it (all when empty)
};

struct StudyOverride {
  std::string id;                   // "" = no override
  Json options = Json::object();    // merged into the variant file (MergeJson)
};

struct StudyFile {
  std::string path;       // absolute
  std::string name;
  std::string out_dir;    // absolute: OUT/runs/<id>/, OUT/data/, OUT/configs/, OUT/logs/
  std::string peers;      // absolute path of a peers baseline (Table 6.1), "" when none
  std::vector<StudyDataset> datasets;
  std::vector<std::string> variants;  // absolute paths
  std::vector<StudyOverride> overrides;  // at least one (the empty override when none given)
  int threads = 1;        // `vismap run --threads` of every run (fixed: --jobs never changes bytes)
};

// One run of the study: everything its child `vismap run` needs, and its frozen record.
struct StudyRun {
  std::string id;
  const StudyDataset* dataset = nullptr;
  std::optional<uint64_t> seed;  // presets only
  std::string variant_path;      // the base variant file (absolute)
  std::string variant_stem;
  const StudyOverride* override_ = nullptr;
  Json effective_variant;        // the variant file merged with the override's options
  std::string descriptor;        // the dataset descriptor the run reads (rendered one for presets)
  std::string data_dir;          // presets: the rendered dataset's folder ("" otherwise)
  std::string run_dir;           // OUT/runs/<id>
  std::string config_path;       // OUT/configs/<id>.json: the effective variant, `vismap run --variant`
  std::string log_path;          // OUT/logs/<id>.log: the child's stdout and stderr
  std::string status_path;       // OUT/status/<id>.json: Done / Failed and the error line
};

// Reads and checks STUDY; InputError "FILE: key 'K': ..." on an unknown key, a wrong type,
// a missing variant or descriptor file, a bad seed, an override that is not a valid variant.
// `out_override` (when not empty) replaces the study's "out" (`vismap study ... --runs DIR`).
StudyFile LoadStudy(const std::string& path, const std::string& out_override = "");

// Every run, in a stable order (datasets, seeds, variants, overrides as listed); checks that
// each effective variant is a valid variant file and that the ids are unique.
std::vector<StudyRun> PlanRuns(const StudyFile& study);

// The runs whose ids are listed (all when `only` is empty); InputError naming an unknown id.
std::vector<const StudyRun*> SelectRuns(const std::vector<StudyRun>& runs, const std::vector<std::string>& only);

// RUN/study_run.json: the frozen record of a run (id, study, dataset, seed, variant, override,
// the effective variant, threads), deterministic bytes (no timings, no host).
Json FrozenRunJson(const StudyFile& study, const StudyRun& run);

}  // namespace vismap::study
