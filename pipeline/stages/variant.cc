#include "pipeline/stages/variant.h"

#include "pipeline/core/errors.h"

namespace vismap {

namespace {

void ReadCorners(JsonFields& f, features::CornerOptions* o) {
  std::string detector = o->detector == features::CornerDetector::kFast ? "fast" : "harris";
  f.ReadChoice("detector", {"fast", "harris"}, &detector);
  o->detector = detector == "fast" ? features::CornerDetector::kFast : features::CornerDetector::kHarris;
  f.Read("pyramid_levels", &o->pyramid_levels);
  f.Read("fast_threshold", &o->fast_threshold);
  f.Read("harris_k", &o->harris_k);
  f.Read("harris_block", &o->harris_block);
  f.Read("harris_quality", &o->harris_quality);
  f.Read("grid_cell", &o->grid_cell);
  f.Read("max_per_cell", &o->max_per_cell);
  f.Read("border", &o->border);
}

}  // namespace

Json Variant::FeaturesJson() const {
  Json c;
  c["detector"] = corners.detector == features::CornerDetector::kFast ? "fast" : "harris";
  c["pyramid_levels"] = corners.pyramid_levels;
  c["fast_threshold"] = corners.fast_threshold;
  c["harris_k"] = corners.harris_k;
  c["harris_block"] = corners.harris_block;
  c["harris_quality"] = corners.harris_quality;
  c["grid_cell"] = corners.grid_cell;
  c["max_per_cell"] = corners.max_per_cell;
  c["border"] = corners.border;
  Json j;
  j["corners"] = c;
  return j;
}

Variant LoadVariant(const std::string& path) {
  const Json j = ReadJsonFile(path);
  if (!j.is_object()) ThrowInputError(path, 0, "a variant file must hold a JSON object");
  Variant v;
  v.source = path;
  JsonFields top(j, path);
  top.Read("name", &v.name);
  std::string comment;
  top.Read("comment", &comment);
  JsonFields feats = top.Object("features");
  JsonFields corners = feats.Object("corners");
  ReadCorners(corners, &v.corners);
  corners.Finish();
  feats.Finish();
  std::string error;
  if (!v.corners.Check(&error)) ThrowInputError(path, 0, "features.corners: " + error);
  top.Object("track");  // checks it is an object and marks the key as known
  v.track.FromJson(j.contains("track") ? j["track"] : Json::object(), path);
  v.eval_given = j.contains("eval");
  if (v.eval_given) {
    top.Object("eval");
    v.eval.FromJson(j["eval"], path);
    if (!v.eval.Check(&error)) ThrowInputError(path, 0, "eval: " + error);
  }
  top.Finish();
  return v;
}

}  // namespace vismap
