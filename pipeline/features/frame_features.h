// Everything the `features` stage computes for one image, and its binary form (the
// per-frame file of the features/ artifact, DESIGN.md "The staged pipeline").
//
// API note (track stage / front-end):
//   FeatureOptions opt;                                     // corners (+ what the variant reads)
//   CameraFeatures cam = ComputeCameraFeatures(grey, opt, /*right_camera=*/false);
//   FrameFeatures frame{index, timestamp, left, right};
//   std::string bytes = SerializeFrameFeatures(frame);      // payload for WriteBinaryArtifact
//   FrameFeatures back = ParseFrameFeatures(bytes, "file");  // InputError when malformed
// Positions are in the pixels of the image as given (distorted if the camera is; use
// UndistortPixels from stereo_matching.h before epipolar search or projection).
//
// Only what the options ask for is computed (issue 12): corners always; SURF blob keypoints
// + descriptors when `surf_keypoints`; the corners' n x n patches when `patches`; SURF
// descriptors at the corners when corner_surf_scale > 0, of the left camera only unless
// corner_surf_cameras is "both" (the tracker describes the right corners itself at keyframes,
// the only frames whose right descriptors it reads).
//
// Payload layout (little-endian, format version kFrameFeaturesVersion = 3; vec<T> is a
// uint64 count, then the values: ByteWriter::PutVector):
//   int32 frame_index, float64 timestamp, then per camera (left, right):
//   uint16 width, height; int32 patch_size; uint32 m corners, then vec<uint16> level_x,
//   vec<uint16> level_y, vec<uint8> level, vec<f32> score, each of m values (x, y are
//   (level_x + 0.5) 2^level - 0.5, recomputed on reading as DetectCorners computes them);
//   vec<uint8> patches (empty, or m x patch_size^2);
//   int32 corner_descriptor_size (0 or 64), then when 64 vec<f32> of m x 64 values
//   (exact: 8-bit descriptors were tried and moved the KITTI slice's ATE, docs/performance.md);
//   uint32 n SURF blobs, n x {f32 x, y, size, scale, angle, response; i8 laplacian, octave,
//   layer}, int32 descriptor_size, vec<f32> of n x descriptor_size.
// Version 2 (before issue 12) stored x, y, int32 levels, SURF blobs always and float
// descriptors of both cameras: ~1.7 MB a 640x480 frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/core/config.h"
#include "pipeline/features/corners.h"
#include "pipeline/features/surf.h"

namespace vismap::features {

constexpr uint32_t kFrameFeaturesVersion = 3;
constexpr const char* kFrameFeaturesMagic = "VMFEATv1";

struct FeatureOptions {
  SurfOptions surf;  // of the blob keypoints, when surf_keypoints
  CornerOptions corners;
  int patch_size = 8;  // PTAM's 8x8: corners whose patch does not fit are dropped
  bool surf_keypoints = false;  // SURF blob keypoints + descriptors (no tracker reads them)
  bool patches = false;         // store the corners' patches (the tracker cuts its own)
  // > 0: SURF descriptors at the corners too, at scale corner_surf_scale x 2^level (thesis
  // Fig. 5.4: corners described by SURF), so the tracker's descriptor matching reads them
  // instead of computing them per frame. 0: not computed.
  double corner_surf_scale = 0.0;
  bool corner_surf_both_cameras = false;  // "corner_surf_cameras": "left" (default) | "both"
  // Upright SURF (U-SURF, Bay et al. 2008 §4.1) at the corners: no orientation assignment, the
  // window axis-aligned. A wheeled robot's camera does not roll, and the orientation pass is
  // about half of the descriptor's time (issue 12). Off by default (the thesis's oriented SURF).
  bool corner_surf_upright = false;
  // "right_camera": "every_frame" (default) | "keyframes". With "keyframes" the features stage
  // computes the left camera only and the tracker detects the right corners (and describes
  // them) itself at the frames it makes keyframes, the only ones that read them (issue 12).
  bool right_camera_keyframes_only = false;
  // "corner_descriptors": "stored" (default) | "memory". With "memory" the features stage still
  // computes the corner descriptors and hands them to a tracker beside it, but its frame files
  // hold none (≈ 9 in 10 of their bytes): a track stage on those files makes them again from the
  // left image and the corners, the same values (issue 12: disk a frame). No effect without
  // corner descriptors.
  bool corner_descriptors_stored = true;
  // "memory" with corner descriptors to keep: the files hold none, a reader makes them again.
  bool CornerDescriptorsInMemoryOnly() const { return !corner_descriptors_stored && corner_surf_scale > 0; }

  // Reads the keys it knows ("surf": {...}, "corners": {...}, "patch_size", ...); unknown
  // keys are errors naming them (JsonFields::Finish).
  static FeatureOptions FromJson(const Json& json, const std::string& source);
  // Only what changes the computed bytes: "surf" only with surf_keypoints, the cameras
  // only with corner descriptors (the features stage's configuration hash).
  Json ToJson() const;
  bool Check(std::string* error) const;
};

struct CameraFeatures {
  int width = 0, height = 0;
  std::vector<SurfKeypoint> surf;
  cv::Mat surf_descriptors;      // CV_32F, surf.size() rows
  std::vector<Corner> corners;   // only corners whose patch fits
  int patch_size = 0;
  std::vector<uint8_t> patches;  // corners.size() x patch_size^2, row-major per patch, or empty
  cv::Mat corner_descriptors;    // CV_32F, corners.size() x 64, or empty
};

struct FrameFeatures {
  int frame_index = 0;
  double timestamp = 0.0;
  CameraFeatures left, right;
};

// `right_camera`: the right image of a pair (corner descriptors only with "both").
CameraFeatures ComputeCameraFeatures(const cv::Mat& grey, const FeatureOptions& options, bool right_camera = false);

// The SURF keypoints DescribeCornersWithSurf describes: each corner at scale surf_scale x 2^level.
std::vector<SurfKeypoint> CornerSurfKeypoints(const std::vector<Corner>& corners, double surf_scale);

// 64-d SURF descriptors (oriented, or upright) at corners, one scale per pyramid level:
// surf_scale x 2^level. Empty for no corners. `threads` > 1 describes slices of the corners on
// that many threads (at most 8): the same bytes as one thread.
cv::Mat DescribeCornersWithSurf(const cv::Mat& grey, const std::vector<Corner>& corners, double surf_scale,
                                bool upright = false, int threads = 1);

// The corner descriptors ComputeCameraFeatures makes for `options` (corner_surf_scale > 0): also
// what a reader of files without them (corner_descriptors "memory") makes again.
cv::Mat DescribeCornersAsOptions(const cv::Mat& grey, const std::vector<Corner>& corners,
                                 const FeatureOptions& options);

std::string SerializeFrameFeatures(const FrameFeatures& frame);
FrameFeatures ParseFrameFeatures(const std::string& payload, const std::string& source);

}  // namespace vismap::features
