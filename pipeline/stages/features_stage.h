// Stage 1, `features` (DESIGN.md): per frame and camera, corners and what the options ask for
// (corner SURF descriptors, patches, SURF blobs), written to RUN/features/ as one versioned binary file per frame
// (frames/NNNNNN.bin, pipeline/features/frame_features.h) plus manifest.json.
//
//   FeaturesStageSummary s = RunFeaturesStage(descriptor, run_dir, FeaturesStageOptions());
//   FrameFeatures f = ReadFeaturesFrame(run_dir + "/features", 12);
//
// Frames run in parallel on `threads` workers; each frame's bytes depend only on the frame
// and the options, so the result is the same for any thread count. Work in progress lives
// in RUN/features.partial/ (each frame file written atomically): an interrupted run resumes
// from the frames already there when the configuration is unchanged. The finished folder
// replaces RUN/features/ by rename. A matching manifest skips the stage (unless `force`).
// The manifest's key covers the options, the descriptor, the segment and the bytes of every
// image read (not paths or timings): re-rendered images are recomputed.
#pragma once

#include <string>

#include "datasets/dataset.h"
#include "pipeline/core/artifact.h"
#include "pipeline/features/frame_features.h"

namespace vismap::stages {

class FeaturesFeed;  // features_feed.h

// features/manifest.json's format version. 2: frame files of version 3 (issue 12).
constexpr int kFeaturesManifestVersion = 2;

struct FeaturesStageOptions {
  features::FeatureOptions features;
  std::string segment;  // the descriptor's segment to use ("" = its default)
  int threads = 0;      // 0: all hardware threads
  bool force = false;   // recompute even when the manifest matches
  int stop_after = -1;  // for tests: stop (as if interrupted) after this many new frames
  int max_frames = 0;   // > 0: only the first N frames of the selection
};

struct FeaturesStageSummary {
  bool skipped = false;     // up to date, nothing done
  bool completed = false;   // false when stopped early (stop_after)
  int frames = 0;           // frames in the dataset selection
  int computed = 0;         // computed in this call
  int reused = 0;           // taken from an interrupted earlier run
  double seconds = 0.0;
  double mean_frame_ms = 0.0;  // per computed frame (both cameras), wall time of one worker
};

// With a `feed`, every frame (in order, computed or resumed) is also handed to the track
// stage running beside it (`vismap run`); the files written are the same.
FeaturesStageSummary RunFeaturesStage(const std::string& dataset_descriptor, const std::string& run_dir,
                                      const FeaturesStageOptions& options, FeaturesFeed* feed = nullptr);

// The frames the stage covers: the selection, cut to options.max_frames.
int FeaturesFrameCount(const StereoDataset& dataset, int max_frames);
// The manifest the stage will write, without counts and timings: what the track stage's
// key holds (ManifestContentHash) and what a finished features/ folder must match.
Manifest WantedFeaturesManifest(const std::string& dataset_descriptor, const StereoDataset& dataset,
                                const FeaturesStageOptions& options);
// True when RUN/features/ matches (the stage would skip).
bool FeaturesStageUpToDate(const std::string& dataset_descriptor, const std::string& run_dir,
                           const FeaturesStageOptions& options);

// The manifest's input hash "dataset" for the first `frames` frames: the descriptor's bytes,
// the segment and DatasetFramesHash (the images' bytes, pipeline/stages/input_hash.h).
std::string FeaturesInputsHash(const std::string& dataset_descriptor, const std::string& segment,
                               const StereoDataset& dataset, int frames);

std::string FeaturesFramePath(const std::string& features_dir, int frame_index);
// Reads one frame of a finished features/ folder; InputError naming the file when it is
// missing, of another version, or corrupt.
features::FrameFeatures ReadFeaturesFrame(const std::string& features_dir, int frame_index);

}  // namespace vismap::stages
