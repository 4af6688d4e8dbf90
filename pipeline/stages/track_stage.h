// The `track` stage (DESIGN.md stages 2-3): runs the front-end over a dataset and writes
//   RUN/keyframes/  manifest.json, frames.csv (status of every frame), keyframes.csv,
//                   trajectory_frames.tum and trajectory_keyframes.tum as tracked (before
//                   later BA windows moved them), keyframes.bin (poses as tracked)
//   RUN/local_ba/   manifest.json, trajectory_keyframes.tum and trajectory_frames.tum after
//                   the last local BA (frames follow their reference keyframe), map.ply,
//                   map.bin (keyframes, points, observations), local_ba.csv (one row per BA),
//                   frame_anchors.csv (each frame's reference keyframe and pose in it)
// Corners come from RUN/features/ (the features stage) when it holds a finished artifact for
// this dataset, else they are detected here with the variant's "features.corners" options.
// Trajectories are TUM (t tx ty tz qx qy qz qw, world_from_left); lost and skipped frames are
// not in them but in frames.csv and the manifest's "lost_frames" / "skipped_frames".
// Both folders are written to a temporary name and renamed into place; a stage whose
// manifests match (configuration, dataset, version) is skipped unless forced.
#pragma once

#include <optional>
#include <string>

#include "pipeline/core/config.h"
#include "pipeline/frontend/map.h"
#include "pipeline/stages/variant.h"

namespace vismap {
namespace stages {
class FeaturesFeed;  // features_feed.h
}

struct TrackStageInputs {
  std::string dataset_descriptor;
  std::string segment;  // dataset segment ("" = the descriptor's default)
  Variant variant;
  std::string run_dir;
  bool force = false;
  int max_frames = 0;  // > 0: only the first N frames (tests, quick looks)
  // Threads the tracker describes corners on when it must (features without corner
  // descriptors: keyframes, SURF coarse passes); 0 = all cores. The bytes do not depend on it.
  int threads = 0;
  // `vismap run`: the frames of the features stage running beside this one (instead of
  // RUN/features/), and the content hash of the manifest it will write.
  stages::FeaturesFeed* features_feed = nullptr;
  std::string features_manifest_hash;
  // `vismap run` before the loops and ba stages: return local_ba/map.bin's map in the result
  // too, so they need not read it back.
  bool keep_map = false;
};

// local_ba/'s format version (its manifest's), for stages that read it. 2: frame_anchors.csv.
constexpr int kLocalBaFormatVersion = 2;

struct TrackStageResult {
  bool skipped = false;  // manifests matched; nothing was recomputed
  std::string keyframes_dir;
  std::string local_ba_dir;
  Json counts;  // the manifest counts
  // With keep_map, when the stage ran: the map it wrote to local_ba/map.bin, as
  // ReadMapBinary returns it (MapAsStored, track_outputs.h).
  std::optional<frontend::Map> map;
};

TrackStageResult RunTrackStage(const TrackStageInputs& inputs);

}  // namespace vismap
