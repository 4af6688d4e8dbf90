// Writers for the track stage's artifacts (see track_stage.h): TUM trajectories, the map as
// PLY, per-frame and per-BA tables, and the binary map / keyframe containers.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/frontend/tracker.h"

namespace vismap {

// TUM text of the frames that have a pose (not lost or skipped), optionally keyframes only:
// as tracked (before any BA), or anchored (each frame follows its reference keyframe's
// current, bundle-adjusted pose: Tracker::AnchoredPose).
enum class PoseVersion { kAsTracked, kAnchored };
std::string TumOfFrames(const frontend::Tracker& tracker, PoseVersion version, bool keyframes_only);
// TUM text of (time, world_from_left) poses.
std::string TumOfPoses(const std::vector<std::pair<double, Rigid3d>>& poses);
std::string FramesCsv(const std::vector<frontend::FrameResult>& results);
std::string LocalBaCsv(const std::vector<frontend::LocalBaSummary>& summaries);
// The real map points only: synthetic ones (odometry fusion, §5.5) are not seen in any image.
std::string MapPly(const frontend::Map& map);
// "VMMAP001" v2: rig, keyframes (pose, left keypoints and descriptors), points (position,
// descriptor, patch, observations, synthetic flag; v2 added the flag).
constexpr uint32_t kMapBinaryVersion = 2;
void WriteMapBinary(const std::string& path, const frontend::Map& map);
// "VMKEYFR1" v2: each keyframe as tracked (before any BA moved it), at full precision: its id
// in map.bin, frame index, time, world_from_left. v1 also held the left keypoints and
// descriptors, a copy of map.bin's (the same Keyframe::features[0]) that no stage read: 409 of
// icg four laps' 1,058 MB (issue 12).
constexpr uint32_t kKeyframesBinaryVersion = 2;
struct TrackedKeyframe {
  int64_t id = 0;  // frontend::KeyframeId::value, as in map.bin
  int frame_index = 0;
  double timestamp = 0.0;
  Rigid3d world_from_left;
};
void WriteKeyframesBinary(const std::string& path, const frontend::Tracker& tracker);
std::vector<TrackedKeyframe> ReadKeyframesBinary(const std::string& path);  // InputError naming the file
// Reads back a map written by WriteMapBinary (for tests and later stages).
frontend::Map ReadMapBinary(const std::string& path);
// The map as ReadMapBinary returns it after WriteMapBinary(map), without the bytes: ids
// re-assigned densely in the stored order, the rig and the poses as read back, only what
// map.bin holds. `vismap run` hands the track stage's map to the loops and ba stages so
// instead of their reading local_ba/map.bin back (issue 12: 2.6 s of bicocca's whole path).
frontend::Map MapAsStored(frontend::Map map);

// local_ba/frame_anchors.csv: every frame with a pose, its reference keyframe and its pose in
// that keyframe (FrameResult::reference_from_left), so a later stage that moves keyframes
// (full_ba/) moves the frames with them as Tracker::AnchoredPose does. Columns: index,
// timestamp, reference_keyframe (-1: none; the pose column is then world_from_left), qx qy
// qz qw tx ty tz, full precision.
struct FrameAnchor {
  int index = 0;
  double timestamp = 0.0;
  frontend::KeyframeId reference_keyframe;
  Rigid3d reference_from_left;  // world_from_left when reference_keyframe is invalid
};
std::string FrameAnchorsCsv(const frontend::Tracker& tracker);
std::vector<FrameAnchor> ReadFrameAnchors(const std::string& path);  // InputError with the line

}  // namespace vismap
