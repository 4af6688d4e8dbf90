// Map building (thesis §5.2-5.3): the stereo keyframe's features, new map points from
// keypoints no map point represents yet (n x n suppression), matched in the right image by
// SURF descriptor (SURF PTAM) or by patch along the epipolar line (Stereo PTAM) and
// triangulated (Eq. 3.8); and the re-observation of existing points in a new keyframe by SURF
// and by patches with the median-reprojection-error check of Fig. 5.5.
//
// Keypoints are corners in both variants, as in Fig. 5.4 (Harris keypoints); SURF PTAM
// describes them with SURF descriptors at a fixed scale per pyramid level, so that the
// same points can be tracked by patches and re-observed by SURF.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "pipeline/frontend/association.h"
#include "pipeline/frontend/frame.h"
#include "pipeline/frontend/map.h"
#include "pipeline/frontend/tracker_options.h"

namespace vismap::frontend {

// Corner pixels of both images and, when `with_descriptors`, SURF descriptors at them
// (unit rows, one per corner).
struct KeyframeFeatures {
  std::vector<Eigen::Vector2d> pixels[2];
  cv::Mat descriptors[2];
};
KeyframeFeatures DescribeKeyframe(const StereoFrame& frame, bool with_descriptors, double surf_scale);
// SURF descriptors (unit rows) at one image's corners, scale surf_scale * 2^level, orientation
// assigned: the features stage's when it computed them at this scale, computed here otherwise
// (and kept in the frame's corner_descriptors, so the next call reads them).
cv::Mat DescribeCorners(const StereoFrame& frame, int side, double surf_scale);
// The same on `threads` threads (the same bytes for any count) instead of the frame's.
cv::Mat DescribeCorners(const StereoFrame& frame, int side, double surf_scale, int threads);
// The right image's part of what a keyframe of `frame` reads that depends on the frame alone,
// made ahead (e.g. on another thread while the frames before it are tracked): the right image and
// corners when the frame makes them lazily (WithRightImage), and with `with_descriptors` their
// descriptors at surf_scale, kept in the frame as DescribeCorners keeps them. With the left's,
// DescribeCorners(*frame, 0, surf_scale, threads), these are the values the keyframe would make
// itself, so the bytes are the same whether or not the frame becomes one; `threads` split the
// describing exactly. Throws what loading or describing throws.
void PrepareRightKeyframeInputs(StereoFrame* frame, bool with_descriptors, double surf_scale, int threads);
// Moves into `frame` what PrepareRightKeyframeInputs (and DescribeCorners for the left) made in
// `prepared` (a copy of the same frame, or of its right image's loaders alone) and `frame` still
// lacks: the right image, the right corners, each side's descriptors at surf_scale.
void TakePreparedKeyframeInputs(StereoFrame* prepared, StereoFrame* frame, double surf_scale);

struct NewPointsSummary {
  int candidates = 0;  // left keypoints outside every occupied n x n neighbourhood
  int stereo_matches = 0;
  int created = 0;
};

// Adds map points for the keyframe `keyframe` (its pose must be set) from the keypoints of
// `features` not within suppression_px / 2 of `occupied_left` pixels.
NewPointsSummary CreateStereoPoints(const StereoFrame& frame, const KeyframeFeatures& features,
                                    KeyframeId keyframe, const std::vector<Eigen::Vector2d>& occupied_left,
                                    const MapPointOptions& options, int patch_size, Map* map);

struct ReobservationSummary {
  int surf_matches = 0;
  int patch_matches = 0;
  double median_surf_px = 0.0;  // reprojection error medians of Fig. 5.5
  double median_patch_px = 0.0;
  bool patches_used = false;
  int observations_added = 0;
};

// Adds left-image observations of existing points to the new keyframe: the patch matches of
// tracking (`patch_matches`, already robustly filtered) and SURF matches of `candidates`
// (map point ids) against the keyframe's descriptors, per options.mode.
// With options.update_appearance, each re-observed point's descriptor and patch become the
// keyframe's at the matched corner (`left_image` is the keyframe's left image).
ReobservationSummary ReobserveInKeyframe(const KeyframeFeatures& features, KeyframeId keyframe,
                                         const std::vector<Association>& patch_matches,
                                         const std::vector<MapPointId>& candidates,
                                         const ReobservationOptions& options, bool have_descriptors,
                                         const cv::Mat& left_image, int patch_size, Map* map);

}  // namespace vismap::frontend
