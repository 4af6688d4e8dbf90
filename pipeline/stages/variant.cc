#include "pipeline/stages/variant.h"

#include "pipeline/core/errors.h"

namespace vismap {

Variant LoadVariant(const std::string& path) { return VariantFromJson(ReadJsonFile(path), path); }

Variant VariantFromJson(const Json& j, const std::string& path) {
  if (!j.is_object()) ThrowInputError(path, 0, "a variant file must hold a JSON object");
  Variant v;
  v.source = path;
  JsonFields top(j, path);
  top.Read("name", &v.name);
  std::string comment;
  top.Read("comment", &comment);
  top.Object("features");  // checks it is an object and marks the key as known
  v.features =
      features::FeatureOptions::FromJson(j.contains("features") ? j["features"] : Json::object(), path);
  std::string error;
  top.Object("track");  // checks it is an object and marks the key as known
  v.track.FromJson(j.contains("track") ? j["track"] : Json::object(), path);
  if (v.features.corner_surf_scale > 0 && v.features.corner_surf_scale != v.track.map_points.surf_scale) {
    ThrowInputError(path, 0,
                    "features.corner_surf_scale must be 0 or equal track.map_points.surf_scale (" +
                        std::to_string(v.track.map_points.surf_scale) + ")");
  }
  if (j.contains("fusion")) {
    top.Object("fusion");  // checks it is an object and marks the key as known
    v.fusion.FromJson(j["fusion"], path);
  }
  if (j.contains("relocalization")) {
    v.relocalization = loop::TrackRelocalizationOptions::FromJson(top.Object("relocalization"));
    if (v.relocalization.enabled && v.track.map_points.source != "surf")
      ThrowInputError(path, 0,
                      "relocalization needs track.map_points.source 'surf' (keyframes with SURF rows)");
  }
  v.eval_given = j.contains("eval");
  if (v.eval_given) {
    top.Object("eval");
    v.eval.FromJson(j["eval"], path);
    v.eval_json = j["eval"];
    if (!v.eval.Check(&error)) ThrowInputError(path, 0, "eval: " + error);
  }
  v.full_ba_given = j.contains("full_ba");
  if (v.full_ba_given) {
    top.Object("full_ba");
    v.full_ba.FromJson(j["full_ba"], path);
  }
  if (j.contains("loops")) {
    v.loops = loop::LoopClosingOptions::FromJson(top.Object("loops"));
    if (v.loops.online.enabled && (!v.loops.enabled || v.track.map_points.source != "surf"))
      ThrowInputError(path, 0,
                      "loops.online needs loops.enabled and track.map_points.source 'surf' (keyframes with "
                      "SURF rows)");
  }
  top.Finish();
  return v;
}

}  // namespace vismap
