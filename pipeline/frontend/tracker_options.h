// Every parameter of the tracker (SPEC.md's parameter table), read from the "track" object of
// a variant file. Defaults live here; unknown keys are errors naming the key.
#pragma once

#include <string>

#include "pipeline/core/config.h"
#include "pipeline/features/stereo_matching.h"
#include "pipeline/frontend/coarse_patch_search.h"
#include "pipeline/frontend/keyframe_policy.h"
#include "pipeline/frontend/local_ba.h"
#include "pipeline/frontend/motion_model.h"
#include "pipeline/frontend/pose_refinement.h"
#include "pipeline/frontend/small_blurry_image.h"
#include "pipeline/frontend/tracking_quality.h"
#include "pipeline/frontend/triangulation.h"

namespace vismap::frontend {

struct PatchTrackingOptions {
  // The first pass: "patch" (§4.2.2.1: patches at level 0 within coarse_radius_px of the
  // motion model's prediction), "surf": SURF descriptors at the frame's corners against the map
  // points' descriptors within coarse_radius_px, for motion between frames too large for a
  // patch search around the motion model's prediction (KITTI drives 1 m a frame), or "pyramid":
  // PTAM's coarse stage, patches at pyramid level coarse_level within coarse_radius_px (level-0
  // pixels) and P3P-RANSAC (coarse_patch_search.h). The fine pass is always by patches.
  std::string coarse = "patch";
  // "always": the coarse pass in every frame; "fine_fails": the fine pass from the prediction
  // first, and the coarse pass (then fine again) only when that is not good tracking
  // (tracking_quality's min_inliers_good and min_ratio_good) — PTAM's coarse stage is for large
  // motion only. The SURF coarse pass is the only reader of a non-keyframe's descriptors, so
  // with "fine_fails" the tracker describes corners itself where needed (features stage:
  // corner_surf_scale 0, issue 12).
  std::string coarse_when = "always";
  int coarse_level = 2;          // "pyramid": the pyramid level searched (features.corners has 3)
  int patch_size = 8;            // PTAM's 8x8 (§3.2.1)
  double coarse_radius_px = 20;  // first search around the motion-model prediction
  // When the SURF or pyramid coarse pass finds fewer than tracking_quality.min_inliers_good
  // inliers, it is retried around the last tracked pose (the motion stopped) and around the
  // prediction with this wider radius (the motion changed faster than the decaying velocity
  // follows, e.g. the start and end of a tight turn); the hypothesis with most RANSAC inliers
  // wins. 0: no retry.
  double coarse_fallback_radius_px = 0;
  double fine_radius_px = 4;    // second search around the pose of the first refinement
  double max_mean_zmssd = 400;  // accept when ZMSSD / n^2 is below (RMS 20 grey levels)
};

struct MapPointOptions {
  // "surf": new points from SURF keypoints matched by descriptor in the right image (SURF
  // PTAM, §5.3); "corners": from corners matched by patches along the epipolar line
  // (Stereo PTAM, §6.3).
  std::string source = "surf";
  // Keyframes carry SURF descriptors at their corners (new points and re-observation read them).
  bool described() const { return source == "surf"; }
  int suppression_px = 8;   // keypoints within n x n of an existing observation are skipped
  double surf_scale = 2.0;  // SURF scale s of descriptors at level-0 corners (x 2^level)
  int max_new_points_per_keyframe = 600;
  features::StereoMatchOptions stereo;
  TriangulationOptions triangulation;
};

struct ReobservationOptions {
  // "surf_with_patch_check": SURF matches, patches too when their median reprojection error is
  // in the range of SURF's (Fig. 5.5; SURF PTAM); "patch": the patch matches of tracking only
  // (Stereo PTAM).
  std::string mode = "surf_with_patch_check";
  double surf_radius_px = 15;       // SURF candidates around the projection
  double surf_max_distance = 0.35;  // descriptor distance (unit-length SURF)
  double surf_ratio = 0.8;
  double median_ratio = 1.5;  // patches used when median_patch <= ratio * median_surf
  // A re-observed point takes its descriptor and patch from this newest keyframe, so its
  // appearance follows the viewpoint (PTAM picks the source keyframe closest in scale and view;
  // the newest is that for a robot driving on). false: the creating keyframe's, as created.
  bool update_appearance = false;
};

struct TrackerOptions {
  int tracking_set_keyframes = 20;    // map points of the last N keyframes (0: all; §6.4)
  bool rotation_prealignment = true;  // small blurry images (§4.2.1)
  int lost_frames_before_reinit = 5;  // then a fresh stereo keyframe continues the map
  MotionModelOptions motion;
  SmallBlurryImageOptions sbi;
  PatchTrackingOptions patches;
  PoseRefinementOptions pose;
  TrackingQualityOptions quality;
  KeyframePolicyOptions keyframes;
  MapPointOptions map_points;
  ReobservationOptions reobservation;
  LocalBaOptions local_ba;
  // 0: each keyframe's local BA runs in line, before the next frame (the thesis, §5.3). n > 0:
  // it solves on another thread while the tracker goes on, and is applied before the n-th
  // frame after the keyframe (or the next keyframe, if sooner) — PTAM's mapping thread (Klein &
  // Murray 2007, §6) at a fixed frame, so the bytes never depend on the threads' speed.
  int local_ba_defer_frames = 0;

  // Reads the "track" object; InputError naming the key on a bad or unknown one.
  void FromJson(const Json& track, const std::string& source);
  Json ToJson() const;
  bool Check(std::string* error) const;
  // The options of the "pyramid" coarse pass.
  CoarsePatchSearchOptions CoarsePatches() const;
};

}  // namespace vismap::frontend
