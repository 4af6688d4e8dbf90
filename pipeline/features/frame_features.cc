#include "pipeline/features/frame_features.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>

#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/parallel_slices.h"
#include "pipeline/features/patch.h"

namespace vismap::features {
namespace {

constexpr int kCornerDescriptorSize = 64;

void PutCamera(ByteWriter* w, const CameraFeatures& c) {
  VISMAP_CHECK(c.width >= 0 && c.width <= 65535 && c.height >= 0 && c.height <= 65535,
               "image size " << c.width << "x" << c.height << " does not fit the features format");
  w->Put<uint16_t>(static_cast<uint16_t>(c.width));
  w->Put<uint16_t>(static_cast<uint16_t>(c.height));
  w->Put<int32_t>(c.patch_size);
  const size_t m = c.corners.size();
  w->Put<uint32_t>(static_cast<uint32_t>(m));
  std::vector<uint16_t> xs(m), ys(m);
  std::vector<uint8_t> levels(m);
  std::vector<float> scores(m);
  for (size_t i = 0; i < m; ++i) {
    const Corner& k = c.corners[i];
    VISMAP_CHECK(k.level >= 0 && k.level < 16 && k.level_x >= 0 && k.level_x <= 65535 && k.level_y >= 0 &&
                     k.level_y <= 65535,
                 "corner out of the features format's range");
    xs[i] = static_cast<uint16_t>(k.level_x);
    ys[i] = static_cast<uint16_t>(k.level_y);
    levels[i] = static_cast<uint8_t>(k.level);
    scores[i] = k.score;
  }
  w->PutVector(xs);
  w->PutVector(ys);
  w->PutVector(levels);
  w->PutVector(scores);
  w->PutVector(c.patches);
  const int dims = c.corner_descriptors.empty() ? 0 : c.corner_descriptors.cols;
  w->Put<int32_t>(dims);
  if (dims > 0) {
    VISMAP_CHECK(dims == kCornerDescriptorSize && c.corner_descriptors.rows == static_cast<int>(m),
                 "corner descriptors do not match the corners");
    VISMAP_CHECK(c.corner_descriptors.isContinuous(), "continuous corner descriptors expected");
    const float* values = c.corner_descriptors.ptr<float>(0);
    w->PutVector(std::vector<float>(values, values + m * dims));
  }
  w->Put<uint32_t>(static_cast<uint32_t>(c.surf.size()));
  for (const SurfKeypoint& k : c.surf) {
    for (float v : {k.x, k.y, k.size, k.scale, k.angle, k.response}) w->Put<float>(v);
    w->Put<int8_t>(k.laplacian);
    w->Put<int8_t>(k.octave);
    w->Put<int8_t>(k.layer);
  }
  const int surf_dims = c.surf.empty() ? 0 : c.surf_descriptors.cols;
  w->Put<int32_t>(surf_dims);
  std::vector<float> values;
  values.reserve(c.surf.size() * surf_dims);
  for (int i = 0; i < static_cast<int>(c.surf.size()); ++i)
    values.insert(values.end(), c.surf_descriptors.ptr<float>(i), c.surf_descriptors.ptr<float>(i) + surf_dims);
  w->PutVector(values);
}

// `payload_size` bounds the counts: nothing is allocated for more items than the bytes hold.
CameraFeatures GetCamera(ByteReader* r, size_t payload_size, const std::string& source) {
  CameraFeatures c;
  c.width = r->Get<uint16_t>();
  c.height = r->Get<uint16_t>();
  c.patch_size = r->Get<int32_t>();
  if (c.patch_size < 0 || c.patch_size > 64) ThrowInputError(source, 0, "bad patch size " + std::to_string(c.patch_size));
  const uint32_t m = r->Get<uint32_t>();
  // A 40-byte file claiming 50 million keypoints allocated 1.4 GB (docs/fuzzing.md).
  constexpr size_t kCornerBytes = 2 * sizeof(uint16_t) + sizeof(uint8_t) + sizeof(float);
  if (m > payload_size / kCornerBytes) ThrowInputError(source, 0, "implausible corner count " + std::to_string(m));
  const std::vector<uint16_t> xs = r->GetVector<uint16_t>(), ys = r->GetVector<uint16_t>();
  const std::vector<uint8_t> levels = r->GetVector<uint8_t>();
  const std::vector<float> scores = r->GetVector<float>();
  if (xs.size() != m || ys.size() != m || levels.size() != m || scores.size() != m)
    ThrowInputError(source, 0, "corner arrays do not match the corner count");
  c.corners.resize(m);
  for (uint32_t i = 0; i < m; ++i) {
    if (levels[i] >= 16) ThrowInputError(source, 0, "bad corner level " + std::to_string(levels[i]));
    Corner& k = c.corners[i];
    k.level_x = xs[i];
    k.level_y = ys[i];
    k.level = levels[i];
    k.score = scores[i];
    const float to_level0 = static_cast<float>(1 << k.level);  // as DetectCorners
    k.x = (k.level_x + 0.5f) * to_level0 - 0.5f;
    k.y = (k.level_y + 0.5f) * to_level0 - 0.5f;
  }
  c.patches = r->GetVector<uint8_t>();  // empty, or every corner's patch
  if (!c.patches.empty() && c.patches.size() != uint64_t{m} * c.patch_size * c.patch_size)
    ThrowInputError(source, 0, "patch bytes do not match the corner count");
  const int dims = r->Get<int32_t>();
  if (dims != 0 && dims != kCornerDescriptorSize)
    ThrowInputError(source, 0, "bad corner descriptor size " + std::to_string(dims));
  if (dims > 0) {
    const std::vector<float> values = r->GetVector<float>();
    if (values.size() != uint64_t{m} * dims) ThrowInputError(source, 0, "corner descriptors do not match the corners");
    c.corner_descriptors.create(static_cast<int>(m), dims, CV_32F);
    std::copy(values.begin(), values.end(), c.corner_descriptors.ptr<float>(0));
  }
  const uint32_t n = r->Get<uint32_t>();
  constexpr size_t kSurfKeypointBytes = 6 * sizeof(float) + 3 * sizeof(int8_t);
  if (n > payload_size / kSurfKeypointBytes)
    ThrowInputError(source, 0, "implausible SURF keypoint count " + std::to_string(n));
  c.surf.resize(n);
  for (SurfKeypoint& k : c.surf) {
    for (float* v : {&k.x, &k.y, &k.size, &k.scale, &k.angle, &k.response}) *v = r->Get<float>();
    k.laplacian = r->Get<int8_t>();
    k.octave = r->Get<int8_t>();
    k.layer = r->Get<int8_t>();
  }
  const int surf_dims = r->Get<int32_t>();
  if (surf_dims != 0 && surf_dims != 64 && surf_dims != 128)
    ThrowInputError(source, 0, "bad SURF descriptor size " + std::to_string(surf_dims));
  if (surf_dims == 0 && n > 0) ThrowInputError(source, 0, "SURF keypoints without descriptors");
  const std::vector<float> values = r->GetVector<float>();
  if (values.size() != uint64_t{n} * surf_dims) ThrowInputError(source, 0, "SURF descriptors do not match the keypoints");
  if (n > 0) {
    c.surf_descriptors.create(static_cast<int>(n), surf_dims, CV_32F);
    std::copy(values.begin(), values.end(), c.surf_descriptors.ptr<float>(0));
  }
  return c;
}

// The Haar response maps worth making for these keypoints: a size's map where its samples
// outnumber a quarter of the image's pixels (a map entry costs a fraction of a sample's nine
// table reads; fewer samples read the table directly). The same bits either way.
HaarResponseMaps PrepareHaarMaps(const IntegralImage& ii, const std::vector<SurfKeypoint>& keypoints,
                                 bool upright, HaarResponseMapStorage* storage) {
  std::array<int64_t, HaarResponseMap::kMaxSize / 2 + 1> samples{};
  auto count = [&samples](int size, int n) {
    if (size <= HaarResponseMap::kMaxSize) samples[size / 2] += n;
  };
  for (const SurfKeypoint& k : keypoints) {
    count(SurfDescriptorHaarSize(k.scale), kSurfDescriptorSamples);
    if (!upright) count(SurfOrientationHaarSize(k.scale), kSurfOrientationSamples);
  }
  HaarResponseMaps maps;
  const int64_t pixels = static_cast<int64_t>(ii.width()) * ii.height();
  for (size_t half = 1; half < samples.size(); ++half) {
    if (samples[half] == 0 || samples[half] * 4 < pixels) continue;
    (*storage)[half].Reset(ii, static_cast<int>(2 * half));
    maps.by_half_size[half] = &(*storage)[half];
  }
  return maps;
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
  fields.Read("surf_keypoints", &o.surf_keypoints);
  fields.Read("patches", &o.patches);
  fields.Read("corner_surf_scale", &o.corner_surf_scale);
  std::string cameras = o.corner_surf_both_cameras ? "both" : "left";
  fields.ReadChoice("corner_surf_cameras", {"left", "both"}, &cameras);
  o.corner_surf_both_cameras = cameras == "both";
  fields.Read("corner_surf_upright", &o.corner_surf_upright);
  std::string right_camera = o.right_camera_keyframes_only ? "keyframes" : "every_frame";
  fields.ReadChoice("right_camera", {"every_frame", "keyframes"}, &right_camera);
  o.right_camera_keyframes_only = right_camera == "keyframes";
  std::string corner_descriptors = o.corner_descriptors_stored ? "stored" : "memory";
  fields.ReadChoice("corner_descriptors", {"stored", "memory"}, &corner_descriptors);
  o.corner_descriptors_stored = corner_descriptors == "stored";
  fields.Finish();
  std::string error;
  if (!o.Check(&error)) ThrowInputError(source, 0, error);
  return o;
}

Json FeatureOptions::ToJson() const {
  Json j = {{"corners",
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
            {"patches", patches},
            {"surf_keypoints", surf_keypoints},
            {"corner_surf_scale", corner_surf_scale}};
  if (corner_surf_scale > 0) j["corner_surf_cameras"] = corner_surf_both_cameras ? "both" : "left";
  if (corner_surf_upright) j["corner_surf_upright"] = true;  // absent when off: hashes as before
  if (right_camera_keyframes_only) j["right_camera"] = "keyframes";  // likewise
  // Likewise, and only with corner descriptors (without, the files are the same).
  if (CornerDescriptorsInMemoryOnly()) j["corner_descriptors"] = "memory";
  if (surf_keypoints)
    j["surf"] = {{"hessian_threshold", surf.hessian_threshold},
                 {"octaves", surf.octaves},
                 {"octave_layers", surf.octave_layers},
                 {"upright", surf.upright},
                 {"extended", surf.extended},
                 {"max_keypoints", surf.max_keypoints},
                 {"geometry", SurfGeometryName(surf.geometry)}};
  return j;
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

CameraFeatures ComputeCameraFeatures(const cv::Mat& grey, const FeatureOptions& options, bool right_camera) {
  std::string error;
  if (!options.Check(&error)) throw InputError("feature options: " + error);
  CameraFeatures c;
  c.width = grey.cols;
  c.height = grey.rows;
  if (options.surf_keypoints) {
    SurfFeatures surf = DetectAndDescribeSurf(grey, options.surf);
    c.surf = std::move(surf.keypoints);
    c.surf_descriptors = surf.descriptors;
  }
  const ImagePyramid pyramid = BuildPyramid(grey, options.corners.pyramid_levels);
  c.patch_size = options.patch_size;
  for (const Corner& corner : DetectCorners(pyramid, options.corners)) {
    const cv::Mat& level = pyramid.levels[corner.level];
    if (!PatchFits(level, corner.level_x, corner.level_y, options.patch_size)) continue;
    c.corners.push_back(corner);
    if (!options.patches) continue;
    const int half = options.patch_size / 2;
    for (int r = 0; r < options.patch_size; ++r) {
      const uint8_t* row = level.ptr<uint8_t>(corner.level_y - half + r) + (corner.level_x - half);
      c.patches.insert(c.patches.end(), row, row + options.patch_size);
    }
  }
  if (options.corner_surf_scale > 0 && (!right_camera || options.corner_surf_both_cameras))
    c.corner_descriptors = DescribeCornersAsOptions(grey, c.corners, options);
  return c;
}

cv::Mat DescribeCornersAsOptions(const cv::Mat& grey, const std::vector<Corner>& corners,
                                 const FeatureOptions& options) {
  return DescribeCornersWithSurf(grey, corners, options.corner_surf_scale, options.corner_surf_upright);
}

std::vector<SurfKeypoint> CornerSurfKeypoints(const std::vector<Corner>& corners, double surf_scale) {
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
  return keypoints;
}

cv::Mat DescribeCornersWithSurf(const cv::Mat& grey, const std::vector<Corner>& corners, double surf_scale,
                                bool upright, int threads) {
  if (corners.empty()) return cv::Mat();
  std::vector<SurfKeypoint> keypoints = CornerSurfKeypoints(corners, surf_scale);
  thread_local IntegralImage ii;  // reused, as DetectAndDescribeSurf: a fresh 1.2 MB table an image costs page faults
  ii.Reset(grey);
  SurfOptions surf;
  surf.upright = upright;
  threads = std::clamp(threads, 1, 8);
  thread_local HaarResponseMapStorage map_storage;
  const HaarResponseMaps maps = PrepareHaarMaps(ii, keypoints, upright, &map_storage);
  if (threads == 1 || keypoints.size() < 64) return DescribeSurf(ii, &keypoints, surf, &maps);
  // Each descriptor depends on its keypoint and the integral image only: chunks of keypoints
  // taken in turn by `threads` threads give the rows of the serial call whichever thread
  // describes which. Taken in turn, not cut in equal slices: a coarse level's corners near the
  // border cost more, and equal slices left one thread waiting ~1 ms a call for the other.
  constexpr size_t kChunk = 64;
  cv::Mat out(static_cast<int>(keypoints.size()), surf.descriptor_size(), CV_32F);
  std::vector<std::exception_ptr> failures((keypoints.size() + kChunk - 1) / kChunk);
  const IntegralImage& table = ii;  // this thread's: a worker naming `ii` would get its own, empty one
  ForChunksInTurn(keypoints.size(), kChunk, threads, [&](size_t begin, size_t end) {
    try {
      std::vector<SurfKeypoint> chunk(keypoints.begin() + begin, keypoints.begin() + end);
      DescribeSurf(table, &chunk, surf, &maps)
          .copyTo(out.rowRange(static_cast<int>(begin), static_cast<int>(end)));
    } catch (...) {
      failures[begin / kChunk] = std::current_exception();
    }
  });
  for (const std::exception_ptr& failure : failures)  // the first chunk's error, as the serial loop
    if (failure) std::rethrow_exception(failure);
  return out;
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
