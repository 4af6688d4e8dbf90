#include "pipeline/frontend/map_builder.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <set>

#include "pipeline/core/parallel_slices.h"
#include "pipeline/core/robust.h"
#include "pipeline/features/frame_features.h"
#include "pipeline/features/patch.h"
#include "pipeline/features/stereo_matching.h"
#include "pipeline/frontend/triangulation.h"

namespace vismap::frontend {

namespace {

// The frame holds the side's descriptors at this scale (the features stage's or an earlier reader's).
bool HasCornerDescriptors(const StereoFrame& frame, int side, double surf_scale) {
  return !frame.corner_descriptors[side].empty() && frame.corner_surf_scale == surf_scale &&
         frame.corner_descriptors[side].rows == static_cast<int>(frame.corners[side].size());
}

// Descriptors made here, kept in the frame for its next reader (unless it holds another scale's).
void KeepCornerDescriptors(const StereoFrame& frame, int side, double surf_scale, const cv::Mat& described) {
  if (frame.corner_surf_scale != 0.0 && frame.corner_surf_scale != surf_scale) return;
  frame.corner_descriptors[side] = described;
  frame.corner_surf_scale = surf_scale;
}

cv::Mat DescribeSide(const StereoFrame& frame, int side, double surf_scale, int threads) {
  return features::DescribeCornersWithSurf(frame.image[side], frame.corners[side], surf_scale,
                                           frame.corner_surf_upright, threads);
}

}  // namespace

cv::Mat DescribeCorners(const StereoFrame& frame, int side, double surf_scale, int threads) {
  // Precomputed by the features stage at the same scale: the same descriptors, read.
  if (HasCornerDescriptors(frame, side, surf_scale)) return frame.corner_descriptors[side];
  const cv::Mat described = DescribeSide(frame, side, surf_scale, threads);
  KeepCornerDescriptors(frame, side, surf_scale, described);
  return described;
}

cv::Mat DescribeCorners(const StereoFrame& frame, int side, double surf_scale) {
  return DescribeCorners(frame, side, surf_scale, frame.threads);
}

void PrepareRightKeyframeInputs(StereoFrame* frame, bool with_descriptors, double surf_scale, int threads) {
  StereoFrame storage;
  if (&WithRightImage(*frame, &storage) == &storage) {
    frame->image[1] = storage.image[1];
    frame->corners[1] = std::move(storage.corners[1]);
  }
  if (with_descriptors) DescribeCorners(*frame, 1, surf_scale, threads);
}

void TakePreparedKeyframeInputs(StereoFrame* prepared, StereoFrame* frame, double surf_scale) {
  if (frame->image[1].empty()) frame->image[1] = prepared->image[1];
  for (int side = 0; side < 2; ++side) {  // before the corners move: the check counts them
    if (!HasCornerDescriptors(*frame, side, surf_scale) && HasCornerDescriptors(*prepared, side, surf_scale))
      KeepCornerDescriptors(*frame, side, surf_scale, prepared->corner_descriptors[side]);
  }
  if (frame->corners[1].empty()) frame->corners[1] = std::move(prepared->corners[1]);
}

KeyframeFeatures DescribeKeyframe(const StereoFrame& frame, bool with_descriptors, double surf_scale) {
  KeyframeFeatures out;
  for (int side = 0; side < 2; ++side) out.pixels[side] = CornerPixels(frame.corners[side]);
  if (!with_descriptors) return out;
  const bool have[2] = {HasCornerDescriptors(frame, 0, surf_scale),
                        HasCornerDescriptors(frame, 1, surf_scale)};
  if (frame.threads < 2 || have[0] || have[1]) {
    for (int side = 0; side < 2; ++side) out.descriptors[side] = DescribeCorners(frame, side, surf_scale);
    return out;
  }
  // Each image on its own thread, integral image and Haar maps included, so nothing one thread
  // writes is read by the other: bicocca's keyframes in `vismap track` describe in 5.9 ms, against
  // 7.9 with each image's corners shared between the two threads and 9.5 on one.
  std::exception_ptr failure[2];
  ForSlices(2, 2, 1, [&](size_t begin, size_t end) {
    for (size_t side = begin; side < end; ++side) {
      try {
        out.descriptors[side] = DescribeSide(frame, static_cast<int>(side), surf_scale, 1);
      } catch (...) {
        failure[side] = std::current_exception();
      }
    }
  });
  for (int side = 0; side < 2; ++side) {  // the left's error first, as the serial loop
    if (failure[side]) std::rethrow_exception(failure[side]);
  }
  for (int side = 0; side < 2; ++side) KeepCornerDescriptors(frame, side, surf_scale, out.descriptors[side]);
  return out;
}

namespace {

std::vector<uint8_t> PatchAt(const cv::Mat& image, const Eigen::Vector2d& pixel, int size) {
  features::Patch p;
  if (!features::ExtractPatch(image, static_cast<int>(std::lround(pixel.x())),
                              static_cast<int>(std::lround(pixel.y())), size, &p)) {
    return {};
  }
  return std::vector<uint8_t>(p.values.begin(), p.values.end());
}

}  // namespace

NewPointsSummary CreateStereoPoints(const StereoFrame& frame, const KeyframeFeatures& features,
                                    KeyframeId keyframe_id, const std::vector<Eigen::Vector2d>& occupied_left,
                                    const MapPointOptions& options, int patch_size, Map* map) {
  NewPointsSummary summary;
  const StereoRig& rig = map->rig();
  const bool use_descriptors =
      options.described() && !features.descriptors[0].empty() && !features.descriptors[1].empty();
  // n x n suppression around every keypoint already represented by a map point (§5.3).
  const PointGrid occupied(occupied_left, rig.left.width, rig.left.height);
  const double half = 0.5 * options.suppression_px;
  std::vector<int> candidates;
  for (size_t i = 0; i < features.pixels[0].size(); ++i) {
    const Eigen::Vector2d& p = features.pixels[0][i];
    bool taken = false;
    for (int j : occupied.Near(p, half * std::sqrt(2.0))) {
      const Eigen::Vector2d d = (occupied_left[j] - p).cwiseAbs();
      taken |= d.x() <= half && d.y() <= half;
    }
    if (!taken) candidates.push_back(static_cast<int>(i));
  }
  summary.candidates = static_cast<int>(candidates.size());
  if (candidates.empty() || features.pixels[1].empty()) return summary;

  features::StereoSide left, right;
  std::vector<cv::Point2f> left_px, right_px;
  for (int i : candidates) left_px.emplace_back(features.pixels[0][i].x(), features.pixels[0][i].y());
  for (const Eigen::Vector2d& p : features.pixels[1]) right_px.emplace_back(p.x(), p.y());
  left.points = features::UndistortPixels(left_px, rig.left);
  right.points = features::UndistortPixels(right_px, rig.right);
  features::StereoMatchOptions stereo = options.stereo;
  stereo.laplacian = false;  // descriptors at corners carry no Laplacian sign
  if (use_descriptors) {
    stereo.cost = features::StereoCost::kDescriptor;
    left.descriptors.create(static_cast<int>(candidates.size()), features.descriptors[0].cols, CV_32F);
    for (size_t k = 0; k < candidates.size(); ++k)
      features.descriptors[0].row(candidates[k]).copyTo(left.descriptors.row(k));
    right.descriptors = features.descriptors[1];
  } else {
    stereo.cost = features::StereoCost::kPatch;
    for (const cv::Point2f& p : left_px) {
      features::Patch patch;
      features::ExtractPatch(frame.image[0], static_cast<int>(std::lround(p.x)),
                             static_cast<int>(std::lround(p.y)), patch_size, &patch);
      left.patches.push_back(patch);
    }
    for (const cv::Point2f& p : right_px) {
      features::Patch patch;
      features::ExtractPatch(frame.image[1], static_cast<int>(std::lround(p.x)),
                             static_cast<int>(std::lround(p.y)), patch_size, &patch);
      right.patches.push_back(patch);
    }
  }
  const features::StereoGeometry geometry =
      features::StereoGeometry::FromCalibration(rig.left.Ideal(), rig.right.Ideal(), rig.right_from_left);
  const std::vector<features::StereoMatch> matches = features::MatchStereo(left, right, geometry, stereo);
  summary.stereo_matches = static_cast<int>(matches.size());

  const Rigid3d world_from_left = map->keyframe(keyframe_id).world_from_left;
  for (const features::StereoMatch& m : matches) {
    if (summary.created >= options.max_new_points_per_keyframe) break;
    const int li = candidates[m.left];
    const Eigen::Vector2d& pl = features.pixels[0][li];
    const Eigen::Vector2d& pr = features.pixels[1][m.right];
    const StereoTriangulation t = TriangulateStereo(rig, pl, pr, options.triangulation);
    if (!t.ok) continue;
    MapPoint point;
    point.position_in_world = world_from_left * t.point_in_left;
    point.source_keyframe = keyframe_id;
    point.patch = PatchAt(frame.image[0], pl, patch_size);
    if (use_descriptors) {
      const float* row = features.descriptors[0].ptr<float>(li);
      point.descriptor.assign(row, row + features.descriptors[0].cols);
    }
    point.observations = {{keyframe_id, CameraSide::kLeft, pl}, {keyframe_id, CameraSide::kRight, pr}};
    map->AddPoint(std::move(point));
    ++summary.created;
  }
  return summary;
}

namespace {

double MedianReprojection(const Map& map, const Rigid3d& cam_from_world,
                          const std::vector<Association>& matches) {
  std::vector<double> errors;
  for (const Association& a : matches) {
    const Eigen::Vector3d p = cam_from_world * map.point(a.id).position_in_world;
    if (p.z() <= 0.0) continue;
    errors.push_back((map.rig().left.Project(p) - a.pixel).norm());
  }
  return Median(errors);
}

}  // namespace

ReobservationSummary ReobserveInKeyframe(const KeyframeFeatures& features, KeyframeId keyframe_id,
                                         const std::vector<Association>& patch_matches,
                                         const std::vector<MapPointId>& candidates,
                                         const ReobservationOptions& options, bool have_descriptors,
                                         const cv::Mat& left_image, int patch_size, Map* map) {
  ReobservationSummary summary;
  const StereoRig& rig = map->rig();
  const Rigid3d cam_from_world = map->CameraFromWorld(keyframe_id, CameraSide::kLeft);
  summary.patch_matches = static_cast<int>(patch_matches.size());
  summary.median_patch_px = MedianReprojection(*map, cam_from_world, patch_matches);

  std::vector<Association> surf_matches;
  if (options.mode == "surf_with_patch_check" && have_descriptors && !features.descriptors[0].empty()) {
    const std::vector<ProjectedPoint> projected =
        ProjectPoints(*map, candidates, cam_from_world, rig.left, 8.0);
    const PointGrid grid(features.pixels[0], rig.left.width, rig.left.height);
    surf_matches = AssociateBySurf(*map, projected, features.pixels[0], features.descriptors[0], grid,
                                   options.surf_radius_px, options.surf_max_distance, options.surf_ratio);
    summary.surf_matches = static_cast<int>(surf_matches.size());
    summary.median_surf_px = MedianReprojection(*map, cam_from_world, surf_matches);
    // Fig. 5.5: patches only when their reprojection errors are in SURF's range.
    summary.patches_used =
        !patch_matches.empty() &&
        summary.median_patch_px <= options.median_ratio * std::max(summary.median_surf_px, 0.5);
  } else {
    summary.patches_used = true;
  }
  std::set<MapPointId> added;
  auto refresh = [&](const Association& a) {
    if (!options.update_appearance) return;
    MapPoint& point = map->mutable_point(a.id);
    const cv::Mat& descriptors = features.descriptors[0];
    if (!point.descriptor.empty() && !descriptors.empty() && a.feature >= 0 && a.feature < descriptors.rows &&
        descriptors.cols == static_cast<int>(point.descriptor.size())) {
      point.descriptor.assign(descriptors.ptr<float>(a.feature),
                              descriptors.ptr<float>(a.feature) + descriptors.cols);
    }
    std::vector<uint8_t> patch = PatchAt(left_image, a.pixel, patch_size);
    if (!patch.empty()) point.patch = std::move(patch);
  };
  for (const Association& a : surf_matches) {
    if (map->HasPoint(a.id) && map->AddObservation(a.id, {keyframe_id, CameraSide::kLeft, a.pixel})) {
      added.insert(a.id);
      refresh(a);
    }
  }
  if (summary.patches_used) {
    for (const Association& a : patch_matches) {
      if (added.count(a.id) || !map->HasPoint(a.id)) continue;
      if (map->AddObservation(a.id, {keyframe_id, CameraSide::kLeft, a.pixel})) {
        added.insert(a.id);
        refresh(a);
      }
    }
  }
  summary.observations_added = static_cast<int>(added.size());
  return summary;
}

}  // namespace vismap::frontend
