#include "pipeline/fusion/fusion_options.h"

#include "pipeline/core/errors.h"
#include "pipeline/core/options_visitor.h"

namespace vismap::fusion {

namespace {

// One description of the fields serves both directions (as tracker_options.cc).
template <typename V>
void Visit(V& v, FusionOptions& o) {
  v("enabled", &o.enabled);
  v.Choice("prediction", {"velocity", "odometry"}, &o.prediction);
  v("min_visual_inliers", &o.min_visual_inliers);
  v("weak_keyframe_points", &o.weak_keyframe_points);
  v.Object("synthetic_points", [&](auto& m) {
    m("enabled", &o.synthetic_points.enabled);
    m("max_points", &o.synthetic_points.max_points);
    m("keyframes", &o.synthetic_points.keyframes);
    m("min_depth_m", &o.synthetic_points.min_depth_m);
    m("max_depth_m", &o.synthetic_points.max_depth_m);
    m("seed", &o.synthetic_points.seed);
  });
  v("odometry_factors", &o.odometry_factors);
  v.Object("odometry_noise", [&](auto& m) {
    m("translation_sigma_per_m", &o.odometry_noise.translation_sigma_per_m);
    m("rotation_sigma_per_m", &o.odometry_noise.rotation_sigma_per_m);
    m("rotation_sigma_per_rad", &o.odometry_noise.rotation_sigma_per_rad);
    m("min_translation_sigma_m", &o.odometry_noise.min_translation_sigma_m);
    m("min_rotation_sigma_rad", &o.odometry_noise.min_rotation_sigma_rad);
    m("out_of_plane_sigma_m", &o.odometry_noise.out_of_plane_sigma_m);
    m("out_of_plane_sigma_rad", &o.odometry_noise.out_of_plane_sigma_rad);
  });
}

}  // namespace

void FusionOptions::FromJson(const Json& fusion, const std::string& source) {
  JsonFields fields(fusion, source, "fusion");
  OptionsReader r{&fields};
  Visit(r, *this);
  fields.Finish();
  std::string error;
  if (!Check(&error)) ThrowInputError(source, 0, "fusion: " + error);
}

Json FusionOptions::ToJson() const {
  Json j = Json::object();
  OptionsWriter w{&j};
  FusionOptions copy = *this;
  Visit(w, copy);
  return j;
}

bool FusionOptions::Check(std::string* error) const {
  const SyntheticPointOptions& s = synthetic_points;
  const OdometryNoiseOptions& n = odometry_noise;
  if (min_visual_inliers < 0 || weak_keyframe_points < 0) {
    *error = "min_visual_inliers and weak_keyframe_points must be >= 0";
    return false;
  }
  if (s.max_points < 1 || s.keyframes < 2 || !(s.min_depth_m > 0.0) || !(s.max_depth_m > s.min_depth_m)) {
    *error = "synthetic_points: max_points >= 1, keyframes >= 2, 0 < min_depth_m < max_depth_m";
    return false;
  }
  if (!(n.translation_sigma_per_m >= 0.0) || !(n.rotation_sigma_per_m >= 0.0) ||
      !(n.rotation_sigma_per_rad >= 0.0) || !(n.min_translation_sigma_m > 0.0) ||
      !(n.min_rotation_sigma_rad > 0.0) || !(n.out_of_plane_sigma_m > 0.0) ||
      !(n.out_of_plane_sigma_rad > 0.0)) {
    *error = "odometry_noise: per-metre and per-radian sigmas >= 0, floors and out-of-plane sigmas > 0";
    return false;
  }
  return true;
}

}  // namespace vismap::fusion
