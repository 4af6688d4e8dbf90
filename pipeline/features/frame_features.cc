#include "pipeline/features/frame_features.h"

#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/features/patch.h"

namespace vismap::features {
namespace {

void PutCamera(ByteWriter* w, const CameraFeatures& c) {
  w->Put<int32_t>(c.width);
  w->Put<int32_t>(c.height);
  w->Put<uint64_t>(c.surf.size());
  for (const SurfKeypoint& k : c.surf) {
    for (float v : {k.x, k.y, k.size, k.scale, k.angle, k.response}) w->Put<float>(v);
    w->Put<int8_t>(k.laplacian);
    w->Put<int8_t>(k.octave);
    w->Put<int8_t>(k.layer);
  }
  const int dims = c.surf.empty() ? 0 : c.surf_descriptors.cols;
  w->Put<int32_t>(dims);
  for (int i = 0; i < static_cast<int>(c.surf.size()); ++i)
    for (int k = 0; k < dims; ++k) w->Put<float>(c.surf_descriptors.at<float>(i, k));
  w->Put<int32_t>(c.patch_size);
  w->Put<uint64_t>(c.corners.size());
  for (const Corner& k : c.corners) {
    w->Put<float>(k.x);
    w->Put<float>(k.y);
    w->Put<float>(k.score);
    w->Put<int32_t>(k.level_x);
    w->Put<int32_t>(k.level_y);
    w->Put<int32_t>(k.level);
  }
  w->PutVector(c.patches);
  const int corner_dims = c.corner_descriptors.empty() ? 0 : c.corner_descriptors.cols;
  w->Put<int32_t>(corner_dims);
  for (int i = 0; corner_dims > 0 && i < c.corner_descriptors.rows; ++i)
    for (int k = 0; k < corner_dims; ++k) w->Put<float>(c.corner_descriptors.at<float>(i, k));
}

// `payload_size` bounds the counts: nothing is allocated for more items than the bytes hold.
CameraFeatures GetCamera(ByteReader* r, size_t payload_size, const std::string& source) {
  CameraFeatures c;
  c.width = r->Get<int32_t>();
  c.height = r->Get<int32_t>();
  const uint64_t n = r->Get<uint64_t>();
  // A 40-byte file claiming 50 million keypoints allocated 1.4 GB (docs/fuzzing.md).
  constexpr size_t kSurfKeypointBytes = 6 * sizeof(float) + 3 * sizeof(int8_t);
  if (n > 50'000'000 || n > payload_size / kSurfKeypointBytes)
    ThrowInputError(source, 0, "implausible SURF keypoint count " + std::to_string(n));
  c.surf.resize(n);
  for (SurfKeypoint& k : c.surf) {
    for (float* v : {&k.x, &k.y, &k.size, &k.scale, &k.angle, &k.response}) *v = r->Get<float>();
    k.laplacian = r->Get<int8_t>();
    k.octave = r->Get<int8_t>();
    k.layer = r->Get<int8_t>();
  }
  const int dims = r->Get<int32_t>();
  if (dims != 0 && dims != 64 && dims != 128) ThrowInputError(source, 0, "bad SURF descriptor size " + std::to_string(dims));
  c.surf_descriptors.create(static_cast<int>(n), dims, CV_32F);
  for (int i = 0; i < static_cast<int>(n); ++i)
    for (int k = 0; k < dims; ++k) c.surf_descriptors.at<float>(i, k) = r->Get<float>();
  c.patch_size = r->Get<int32_t>();
  if (c.patch_size < 0 || c.patch_size > 64) ThrowInputError(source, 0, "bad patch size " + std::to_string(c.patch_size));
  const uint64_t m = r->Get<uint64_t>();
  constexpr size_t kCornerBytes = 3 * sizeof(float) + 3 * sizeof(int32_t);
  if (m > 50'000'000 || m > payload_size / kCornerBytes)
    ThrowInputError(source, 0, "implausible corner count " + std::to_string(m));
  c.corners.resize(m);
  for (Corner& k : c.corners) {
    k.x = r->Get<float>();
    k.y = r->Get<float>();
    k.score = r->Get<float>();
    k.level_x = r->Get<int32_t>();
    k.level_y = r->Get<int32_t>();
    k.level = r->Get<int32_t>();
  }
  c.patches = r->GetVector<uint8_t>();
  if (c.patches.size() != m * static_cast<uint64_t>(c.patch_size) * c.patch_size)
    ThrowInputError(source, 0, "patch bytes do not match the corner count");
  const int corner_dims = r->Get<int32_t>();
  if (corner_dims != 0 && corner_dims != 64)
    ThrowInputError(source, 0, "bad corner descriptor size " + std::to_string(corner_dims));
  if (corner_dims > 0) {
    c.corner_descriptors.create(static_cast<int>(m), corner_dims, CV_32F);
    for (int i = 0; i < static_cast<int>(m); ++i)
      for (int k = 0; k < corner_dims; ++k) c.corner_descriptors.at<float>(i, k) = r->Get<float>();
  }
  return c;
}

}  // namespace

FeatureOptions FeatureOptions::FromJson(const Json& json, const std::string& source) {
  FeatureOptions o;
  JsonFields fields(json, source);
  JsonFields surf = fields.Object("surf");
  surf.Read("hessian_threshold", &o.surf.hessian_threshold);
  surf.Read("octaves", &o.surf.octaves);
  surf.Read("octave_layers", &o.surf.octave_layers);
  surf.Read("upright", &o.surf.upright);
  surf.Read("extended", &o.surf.extended);
  surf.Read("max_keypoints", &o.surf.max_keypoints);
  std::string geometry = SurfGeometryName(o.surf.geometry);
  surf.ReadChoice("geometry", {"opencv", "papers"}, &geometry);
  o.surf.geometry = geometry == "papers" ? SurfGeometry::kPapers : SurfGeometry::kOpenCv;
  surf.Finish();
  JsonFields corners = fields.Object("corners");
  std::string detector = o.corners.detector == CornerDetector::kFast ? "fast" : "harris";
  corners.ReadChoice("detector", {"fast", "harris"}, &detector);
  o.corners.detector = detector == "fast" ? CornerDetector::kFast : CornerDetector::kHarris;
  corners.Read("pyramid_levels", &o.corners.pyramid_levels);
  corners.Read("fast_threshold", &o.corners.fast_threshold);
  corners.Read("harris_k", &o.corners.harris_k);
  corners.Read("harris_block", &o.corners.harris_block);
  corners.Read("harris_quality", &o.corners.harris_quality);
  corners.Read("grid_cell", &o.corners.grid_cell);
  corners.Read("max_per_cell", &o.corners.max_per_cell);
  corners.Read("border", &o.corners.border);
  corners.Finish();
  fields.Read("patch_size", &o.patch_size);
  fields.Read("corner_surf_scale", &o.corner_surf_scale);
  fields.Finish();
  std::string error;
  if (!o.Check(&error)) ThrowInputError(source, 0, error);
  return o;
}

Json FeatureOptions::ToJson() const {
  return {{"surf",
           {{"hessian_threshold", surf.hessian_threshold},
            {"octaves", surf.octaves},
            {"octave_layers", surf.octave_layers},
            {"upright", surf.upright},
            {"extended", surf.extended},
            {"max_keypoints", surf.max_keypoints},
            {"geometry", SurfGeometryName(surf.geometry)}}},
          {"corners",
           {{"detector", corners.detector == CornerDetector::kFast ? "fast" : "harris"},
            {"pyramid_levels", corners.pyramid_levels},
            {"fast_threshold", corners.fast_threshold},
            {"harris_k", corners.harris_k},
            {"harris_block", corners.harris_block},
            {"harris_quality", corners.harris_quality},
            {"grid_cell", corners.grid_cell},
            {"max_per_cell", corners.max_per_cell},
            {"border", corners.border}}},
          {"patch_size", patch_size},
          {"corner_surf_scale", corner_surf_scale}};
}

bool FeatureOptions::Check(std::string* error) const {
  if (!surf.Check(error) || !corners.Check(error)) return false;
  if (patch_size < 2 || patch_size > 32 || patch_size % 2 != 0) {
    if (error) *error = "patch_size must be even and in 2..32";
    return false;
  }
  if (!(corner_surf_scale >= 0.0 && corner_surf_scale <= 16.0)) {
    if (error) *error = "corner_surf_scale must be in [0, 16] (0: no corner descriptors)";
    return false;
  }
  return true;
}

CameraFeatures ComputeCameraFeatures(const cv::Mat& grey, const FeatureOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw InputError("feature options: " + error);
  CameraFeatures c;
  c.width = grey.cols;
  c.height = grey.rows;
  SurfFeatures surf = DetectAndDescribeSurf(grey, options.surf);
  c.surf = std::move(surf.keypoints);
  c.surf_descriptors = surf.descriptors;
  const ImagePyramid pyramid = BuildPyramid(grey, options.corners.pyramid_levels);
  c.patch_size = options.patch_size;
  for (const Corner& corner : DetectCorners(pyramid, options.corners)) {
    Patch p;
    if (!ExtractPatch(pyramid.levels[corner.level], corner.level_x, corner.level_y, options.patch_size, &p)) continue;
    c.corners.push_back(corner);
    for (float v : p.values) c.patches.push_back(static_cast<uint8_t>(v));
  }
  if (options.corner_surf_scale > 0) c.corner_descriptors = DescribeCornersWithSurf(grey, c.corners, options.corner_surf_scale);
  return c;
}

cv::Mat DescribeCornersWithSurf(const cv::Mat& grey, const std::vector<Corner>& corners, double surf_scale) {
  if (corners.empty()) return cv::Mat();
  std::vector<SurfKeypoint> keypoints;
  keypoints.reserve(corners.size());
  for (const Corner& c : corners) {
    SurfKeypoint k;
    k.x = c.x;
    k.y = c.y;
    k.scale = static_cast<float>(surf_scale * (1 << c.level));  // one scale per pyramid level
    k.size = k.scale * 9.f / 1.2f;
    keypoints.push_back(k);
  }
  return DescribeSurf(grey, &keypoints, SurfOptions());
}

std::string SerializeFrameFeatures(const FrameFeatures& frame) {
  ByteWriter w;
  w.Put<int32_t>(frame.frame_index);
  w.Put<double>(frame.timestamp);
  PutCamera(&w, frame.left);
  PutCamera(&w, frame.right);
  return w.bytes();
}

FrameFeatures ParseFrameFeatures(const std::string& payload, const std::string& source) {
  ByteReader r(payload, source);
  FrameFeatures f;
  f.frame_index = r.Get<int32_t>();
  f.timestamp = r.Get<double>();
  f.left = GetCamera(&r, payload.size(), source);
  f.right = GetCamera(&r, payload.size(), source);
  if (!r.AtEnd()) ThrowInputError(source, 0, "trailing bytes after the frame features");
  return f;
}

}  // namespace vismap::features
