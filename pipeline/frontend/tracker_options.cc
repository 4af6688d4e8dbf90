#include "pipeline/frontend/tracker_options.h"

#include "pipeline/core/errors.h"
#include "pipeline/core/options_visitor.h"

namespace vismap::frontend {

namespace {

// The fields, once, for reading and writing (core/options_visitor.h).
template <typename V>
void Visit(V& v, TrackerOptions& o) {
  v("tracking_set_keyframes", &o.tracking_set_keyframes);
  v("rotation_prealignment", &o.rotation_prealignment);
  v("lost_frames_before_reinit", &o.lost_frames_before_reinit);
  v.Object("motion_model", [&](auto& m) {
    m("decay", &o.motion.decay);
    m("max_extrapolation_s", &o.motion.max_extrapolation_s);
  });
  v.Object("small_blurry_image", [&](auto& m) {
    m("width", &o.sbi.width);
    m("height", &o.sbi.height);
    m("blur_sigma_px", &o.sbi.blur_sigma_px);
    m("max_iterations", &o.sbi.max_iterations);
  });
  v.Object("patch_tracking", [&](auto& m) {
    m.Choice("coarse", {"patch", "surf", "pyramid"}, &o.patches.coarse);
    m.Choice("coarse_when", {"always", "fine_fails"}, &o.patches.coarse_when);
    m("coarse_level", &o.patches.coarse_level);
    m("patch_size", &o.patches.patch_size);
    m("coarse_radius_px", &o.patches.coarse_radius_px);
    m("coarse_fallback_radius_px", &o.patches.coarse_fallback_radius_px);
    m("fine_radius_px", &o.patches.fine_radius_px);
    m("max_mean_zmssd", &o.patches.max_mean_zmssd);
  });
  v.Object("pose_refinement", [&](auto& m) {
    m("max_iterations", &o.pose.max_iterations);
    m("tukey_c", &o.pose.tukey_c);
    m("min_sigma_px", &o.pose.min_sigma_px);
    m("max_final_sigma_px", &o.pose.max_final_sigma_px);
    m("min_correspondences", &o.pose.min_correspondences);
  });
  v.Object("tracking_quality", [&](auto& m) {
    m("min_inliers_good", &o.quality.min_inliers_good);
    m("min_ratio_good", &o.quality.min_ratio_good);
    m("min_inliers_tracked", &o.quality.min_inliers_tracked);
    m("min_ratio_tracked", &o.quality.min_ratio_tracked);
  });
  v.Object("keyframes", [&](auto& m) {
    m("max_hull_fraction", &o.keyframes.max_hull_fraction);
    m("min_keypoints_outside", &o.keyframes.min_keypoints_outside);
    m("navigation_distance_m", &o.keyframes.navigation_distance_m);
    m("min_exploration_distance_m", &o.keyframes.min_exploration_distance_m);
    m("min_exploration_rotation_deg", &o.keyframes.min_exploration_rotation_deg);
    m("navigation_rotation_deg", &o.keyframes.navigation_rotation_deg);
  });
  v.Object("map_points", [&](auto& m) {
    m.Choice("source", {"surf", "corners"}, &o.map_points.source);
    m("suppression_px", &o.map_points.suppression_px);
    m("surf_scale", &o.map_points.surf_scale);
    m("max_new_points_per_keyframe", &o.map_points.max_new_points_per_keyframe);
    m.Object("stereo", [&](auto& s) {
      s("epipolar_band", &o.map_points.stereo.epipolar_band);
      s("min_disparity", &o.map_points.stereo.min_disparity);
      s("max_disparity", &o.map_points.stereo.max_disparity);
      s("ratio", &o.map_points.stereo.ratio);
      s("max_descriptor_distance", &o.map_points.stereo.max_descriptor_distance);
      s("laplacian", &o.map_points.stereo.laplacian);
      s("max_mean_zmssd", &o.map_points.stereo.max_mean_zmssd);
    });
    m.Object("triangulation", [&](auto& t) {
      t("min_depth_m", &o.map_points.triangulation.min_depth_m);
      t("max_depth_m", &o.map_points.triangulation.max_depth_m);
      t("min_parallax_deg", &o.map_points.triangulation.min_parallax_deg);
      t("max_reprojection_px", &o.map_points.triangulation.max_reprojection_px);
    });
  });
  v.Object("reobservation", [&](auto& m) {
    m.Choice("mode", {"surf_with_patch_check", "patch"}, &o.reobservation.mode);
    m("surf_radius_px", &o.reobservation.surf_radius_px);
    m("surf_max_distance", &o.reobservation.surf_max_distance);
    m("surf_ratio", &o.reobservation.surf_ratio);
    m("median_ratio", &o.reobservation.median_ratio);
    m("update_appearance", &o.reobservation.update_appearance);
  });
  v.Object("local_ba", [&](auto& m) {
    m("window_keyframes", &o.local_ba.window_keyframes);
    m("max_iterations", &o.local_ba.max_iterations);
    m("robust_rounds", &o.local_ba.robust_rounds);
    m("tukey_c", &o.local_ba.tukey_c);
    m("min_sigma_px", &o.local_ba.min_sigma_px);
    m("remove_outliers", &o.local_ba.remove_outliers);
    m("min_observations", &o.local_ba.min_observations);
    m("defer_frames", &o.local_ba_defer_frames);
  });
}

}  // namespace

void TrackerOptions::FromJson(const Json& track, const std::string& source) {
  JsonFields fields(track, source, "track");
  OptionsReader r{&fields};
  Visit(r, *this);
  fields.Finish();
  std::string error;
  if (!Check(&error)) ThrowInputError(source, 0, error);
}

Json TrackerOptions::ToJson() const {
  Json j = Json::object();
  OptionsWriter w{&j};
  Visit(w, const_cast<TrackerOptions&>(*this));
  return j;
}

bool TrackerOptions::Check(std::string* error) const {
  if (local_ba_defer_frames < 0) {
    *error = "track.local_ba.defer_frames must be >= 0";
    return false;
  }
  if (tracking_set_keyframes < 0 || lost_frames_before_reinit < 1) {
    *error = "track: tracking_set_keyframes >= 0 and lost_frames_before_reinit >= 1";
    return false;
  }
  if (patches.patch_size < 4 || !(patches.coarse_radius_px > 0) || !(patches.fine_radius_px > 0) ||
      !(patches.max_mean_zmssd > 0) || !(patches.coarse_fallback_radius_px >= 0)) {
    *error = "track.patch_tracking: patch_size >= 4, positive radii and threshold, fallback radius >= 0";
    return false;
  }
  if (patches.coarse == "pyramid" && !CoarsePatches().Check(error)) return false;
  if (patches.coarse_when == "fine_fails" && patches.coarse == "patch") {
    *error = "track.patch_tracking.coarse_when: \"fine_fails\" needs coarse \"surf\" or \"pyramid\"";
    return false;
  }
  if (map_points.suppression_px < 0 || map_points.max_new_points_per_keyframe < 1) {
    *error = "track.map_points: suppression_px >= 0, max_new_points_per_keyframe >= 1";
    return false;
  }
  if (!(reobservation.median_ratio > 0) || !(reobservation.surf_radius_px > 0)) {
    *error = "track.reobservation: median_ratio and surf_radius_px must be > 0";
    return false;
  }
  return motion.Check(error) && sbi.Check(error) && pose.Check(error) && quality.Check(error) &&
         keyframes.Check(error) && map_points.stereo.Check(error) && map_points.triangulation.Check(error) &&
         local_ba.Check(error);
}

CoarsePatchSearchOptions TrackerOptions::CoarsePatches() const {
  CoarsePatchSearchOptions c;
  c.level = patches.coarse_level;
  c.radius_px = patches.coarse_radius_px;
  c.patch_size = patches.patch_size;
  c.max_mean_zmssd = patches.max_mean_zmssd;
  c.ransac.min_inliers = quality.min_inliers_tracked;
  return c;
}

}  // namespace vismap::frontend
