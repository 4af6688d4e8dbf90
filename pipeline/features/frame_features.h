// Everything the `features` stage computes for one image, and its binary form (the
// per-frame file of the features/ artifact, DESIGN.md "The staged pipeline").
//
// API note (track stage / front-end):
//   FeatureOptions opt;                                     // SURF + corners + patch size
//   CameraFeatures cam = ComputeCameraFeatures(grey, opt);  // one image
//   FrameFeatures frame{index, timestamp, left, right};
//   std::string bytes = SerializeFrameFeatures(frame);      // payload for WriteBinaryArtifact
//   FrameFeatures back = ParseFrameFeatures(bytes, "file");  // InputError when malformed
// Positions are in the pixels of the image as given (distorted if the camera is; use
// UndistortPixels from stereo_matching.h before epipolar search or projection).
//
// Payload layout (little-endian, format version kFrameFeaturesVersion):
//   int32 frame_index, float64 timestamp, then per camera (left, right):
//   int32 width, height; SURF: uint64 n, n x {f32 x, y, size, scale, angle, response;
//   i8 laplacian, octave, layer}, int32 descriptor_size, n x descriptor_size f32;
//   corners: int32 patch_size, uint64 m, m x {f32 x, y, score; i32 level_x, level_y, level},
//   m x patch_size^2 uint8 patch pixels; int32 corner_descriptor_size (0 or 64),
//   m x corner_descriptor_size f32: SURF descriptors at the corners (version 2).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/core/config.h"
#include "pipeline/features/corners.h"
#include "pipeline/features/surf.h"

namespace vismap::features {

constexpr uint32_t kFrameFeaturesVersion = 2;
constexpr const char* kFrameFeaturesMagic = "VMFEATv1";

struct FeatureOptions {
  SurfOptions surf;
  CornerOptions corners;
  int patch_size = 8;  // PTAM's 8x8
  // > 0: SURF descriptors at every corner too, at scale corner_surf_scale x 2^level (thesis
  // Fig. 5.4: corners described by SURF), so the tracker's descriptor matching reads them
  // instead of computing them per frame. 0: not computed.
  double corner_surf_scale = 0.0;

  // Reads the keys it knows ("surf": {...}, "corners": {...}, "patch_size"); unknown keys
  // are errors naming them (JsonFields::Finish).
  static FeatureOptions FromJson(const Json& json, const std::string& source);
  Json ToJson() const;
  bool Check(std::string* error) const;
};

struct CameraFeatures {
  int width = 0, height = 0;
  std::vector<SurfKeypoint> surf;
  cv::Mat surf_descriptors;      // CV_32F, surf.size() rows
  std::vector<Corner> corners;   // only corners whose patch fits
  int patch_size = 0;
  std::vector<uint8_t> patches;  // corners.size() x patch_size^2, row-major per patch
  cv::Mat corner_descriptors;    // CV_32F, corners.size() x 64, or empty
};

struct FrameFeatures {
  int frame_index = 0;
  double timestamp = 0.0;
  CameraFeatures left, right;
};

CameraFeatures ComputeCameraFeatures(const cv::Mat& grey, const FeatureOptions& options);

// 64-d SURF descriptors (oriented) at corners, one scale per pyramid level:
// surf_scale x 2^level. Empty for no corners.
cv::Mat DescribeCornersWithSurf(const cv::Mat& grey, const std::vector<Corner>& corners, double surf_scale);

std::string SerializeFrameFeatures(const FrameFeatures& frame);
FrameFeatures ParseFrameFeatures(const std::string& payload, const std::string& source);

}  // namespace vismap::features
