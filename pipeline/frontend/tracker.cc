#include "pipeline/frontend/tracker.h"

#include <algorithm>
#include <limits>

#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/frontend/association.h"
#include "pipeline/frontend/coarse_pose.h"
#include "pipeline/frontend/keyframe_policy.h"
#include "pipeline/frontend/map_builder.h"
#include "pipeline/frontend/pose_refinement.h"

namespace vismap::frontend {

const char* FrameStatusName(FrameStatus status) {
  switch (status) {
    case FrameStatus::kInitialized:
      return "initialized";
    case FrameStatus::kTracked:
      return "tracked";
    case FrameStatus::kLost:
      return "lost";
    case FrameStatus::kReinitialized:
      return "reinitialized";
    case FrameStatus::kSkipped:
      return "skipped";
    case FrameStatus::kOdometry:
      return "odometry";
    case FrameStatus::kRelocalized:
      return "relocalized";
  }
  return "?";
}

Tracker::Tracker(StereoRig rig, TrackerOptions options)
    : options_(std::move(options)), map_(std::move(rig)), motion_(options_.motion) {
  std::string error;
  VISMAP_CHECK(options_.Check(&error), error);
  if (options_.patches.coarse == "pyramid") coarse_patches_ = CoarsePatchSearch(options_.CoarsePatches());
}

const std::vector<MapPointId>& Tracker::TrackingSet() {
  if (tracking_set_valid_) return tracking_set_;
  std::set<MapPointId> ids;
  if (options_.tracking_set_keyframes == 0) {
    for (const auto& [id, p] : map_.points()) {
      if (!p.synthetic) ids.insert(id);
    }
  } else {
    for (KeyframeId k : TrackingKeyframes()) {
      for (MapPointId p : map_.PointsObservedBy(k)) {
        if (!map_.point(p).synthetic) ids.insert(p);  // synthetic points have no appearance
      }
    }
  }
  tracking_set_.assign(ids.begin(), ids.end());
  tracking_set_valid_ = true;
  return tracking_set_;
}

void Tracker::NearestKeyframe(const Rigid3d& world_from_left, double* distance_m,
                              double* rotation_deg) const {
  *distance_m = std::numeric_limits<double>::infinity();
  *rotation_deg = 0.0;
  for (const auto& [id, kf] : map_.keyframes()) {
    const double d = (kf.world_from_left.translation - world_from_left.translation).norm();
    if (d < *distance_m) {
      *distance_m = d;
      *rotation_deg =
          RotationAngle(
              (kf.world_from_left.rotation.inverse() * world_from_left.rotation).toRotationMatrix()) *
          180.0 / M_PI;
    }
  }
}

bool Tracker::KeyframeDueAt(double timestamp) const {
  if (!have_map_ || !motion_.has_pose() || map_.keyframes().empty()) return false;
  double distance = 0.0, rotation = 0.0;
  NearestKeyframe(motion_.Predict(timestamp), &distance, &rotation);
  return NavigationKeyframeDue(distance, rotation, options_.keyframes);
}

// Keeps the keyframe's keypoints (both images) and left descriptors for re-observation.
void Tracker::StoreKeyframeFeatures(KeyframeId id, const KeyframeFeatures& features) {
  Keyframe& stored = map_.mutable_keyframe(id);
  stored.features[0].keypoints = features.pixels[0];
  stored.features[1].keypoints = features.pixels[1];
  if (!features.descriptors[0].empty()) {
    stored.features[0].descriptor_size = features.descriptors[0].cols;
    stored.features[0].descriptors.assign(
        features.descriptors[0].ptr<float>(0),
        features.descriptors[0].ptr<float>(0) + features.descriptors[0].total());
  }
  if (relocalization_) relocalization_->OnKeyframe(map_, id);
}

bool Tracker::StartMap(const StereoFrame& given, const Rigid3d& world_from_predicted, FrameResult* result) {
  // The map may change from here on; the prediction moves with the BA's keyframe.
  Rigid3d world_from_left = world_from_predicted;
  FinishPendingBa(&result->time.local_ba, &world_from_left);
  const Stopwatch watch;
  StereoFrame storage;
  const StereoFrame& frame = WithRightImage(given, &storage);
  Keyframe kf;
  kf.frame_index = frame.index;
  kf.timestamp = frame.timestamp;
  kf.world_from_left = world_from_left;
  const bool descriptors = options_.map_points.described();
  const KeyframeFeatures features = DescribeKeyframe(frame, descriptors, options_.map_points.surf_scale);
  const int min_points = 2 * options_.quality.min_inliers_tracked;
  // Check the pair before committing a keyframe: a black or textureless pair yields nothing.
  if (static_cast<int>(features.pixels[0].size()) < min_points) {
    result->note = "too few corners to start a map (" + std::to_string(features.pixels[0].size()) + ")";
    return false;
  }
  const KeyframeId id = map_.AddKeyframe(kf);
  const NewPointsSummary created =
      CreateStereoPoints(frame, features, id, {}, options_.map_points, options_.patches.patch_size, &map_);
  LogVerbose("frame " + std::to_string(frame.index) + ": map start with " +
             std::to_string(features.pixels[0].size()) + "/" + std::to_string(features.pixels[1].size()) +
             " corners, " + std::to_string(created.stereo_matches) + " stereo matches, " +
             std::to_string(created.created) + " points");
  if (created.created < min_points) {
    for (MapPointId p :
         std::vector<MapPointId>(map_.PointsObservedBy(id).begin(), map_.PointsObservedBy(id).end())) {
      map_.RemovePoint(p);
    }
    map_.RemoveKeyframe(id);
    result->note = "too few stereo points to start a map (" + std::to_string(created.created) + ")";
    return false;
  }
  StoreKeyframeFeatures(id, features);
  if (options_.patches.coarse == "pyramid") coarse_patches_.AddKeyframe(id, frame.image[0]);
  OfferToLoopClosing(id, !anchors_.empty(), result);
  anchors_.insert(id);
  tracking_set_valid_ = false;
  revisit_origin_ = world_from_left.translation;
  result->keyframe = true;
  result->new_points = created.created;
  result->time.map_building += watch.Seconds();
  return true;
}

Tracker::CoarseHypothesis Tracker::CoarseBySurf(const std::vector<Eigen::Vector2d>& corners,
                                                const cv::Mat& descriptors, const PointGrid& grid,
                                                const Rigid3d& prior_cam_from_world, double radius_px,
                                                double border, int threads) {
  const PinholeCamera& camera = map_.rig().left;
  CoarseHypothesis h;
  h.cam_from_world = prior_cam_from_world;
  const std::vector<ProjectedPoint> projected =
      ProjectPoints(map_, TrackingSet(), prior_cam_from_world, camera, border);
  h.projected = static_cast<int>(projected.size());
  const std::vector<Association> matches =
      AssociateBySurf(map_, projected, corners, descriptors, grid, radius_px,
                      options_.reobservation.surf_max_distance, options_.reobservation.surf_ratio, threads);
  std::vector<Correspondence2d3d> correspondences;
  for (const Association& a : matches)
    correspondences.push_back({map_.point(a.id).position_in_world, a.pixel});
  // Descriptor matches over a wide window hold many outliers: RANSAC first, then only its
  // inliers go to the robust refinement.
  std::vector<bool> ransac_inlier;
  CoarsePoseOptions coarse;
  coarse.min_inliers = options_.quality.min_inliers_tracked;
  Rigid3d pose = prior_cam_from_world;
  if (!CoarsePoseRansac(camera, correspondences, coarse, &pose, &ransac_inlier)) return h;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (ransac_inlier[i]) h.matches.push_back(matches[i]);
  }
  h.cam_from_world = pose;
  return h;
}

bool Tracker::TrackPass(const StereoFrame& frame, int pass, const TrackPassFrame& f, Rigid3d* cam_from_world,
                        FrameResult* result, std::vector<Association>* inliers) {
  const PinholeCamera& camera = map_.rig().left;
  const std::vector<Eigen::Vector2d>& corners = f.corners;
  const PointGrid& grid = f.grid;
  const double border = f.border;
  Stopwatch watch;
  std::vector<Association> matches;
  Rigid3d candidate = *cam_from_world;
  int projected_count = 0;
  if (pass == 0 && options_.patches.coarse == "surf") {
    const cv::Mat descriptors = DescribeCorners(frame, 0, options_.map_points.surf_scale);
    CoarseHypothesis best = CoarseBySurf(corners, descriptors, grid, *cam_from_world,
                                         options_.patches.coarse_radius_px, border, frame.threads);
    const int enough = options_.quality.min_inliers_good;
    if (static_cast<int>(best.matches.size()) < enough && options_.patches.coarse_fallback_radius_px > 0) {
      // The decaying velocity lags behind sudden changes of motion (a tight turn starting or
      // ending): try "the motion stopped" and a wider window around the prediction.
      const CoarseHypothesis held = CoarseBySurf(corners, descriptors, grid, motion_.last_pose().Inverse(),
                                                 options_.patches.coarse_radius_px, border, frame.threads);
      const CoarseHypothesis wide =
          CoarseBySurf(corners, descriptors, grid, *cam_from_world,
                       options_.patches.coarse_fallback_radius_px, border, frame.threads);
      const int before = static_cast<int>(best.matches.size());
      if (held.matches.size() > best.matches.size()) best = held;
      if (wide.matches.size() > best.matches.size()) best = wide;
      if (static_cast<int>(best.matches.size()) > before) {
        result->note = "coarse fallback: " + std::to_string(before) + " -> " +
                       std::to_string(best.matches.size()) + " inliers";
      }
    }
    projected_count = best.projected;
    matches = std::move(best.matches);
    candidate = best.cam_from_world;
  } else if (pass == 0 && options_.patches.coarse == "pyramid") {
    const CoarsePatchResult coarse = coarse_patches_.SearchWithFallback(
        map_, TrackingSet(), frame.image[0], frame.corners[0], *cam_from_world, motion_.last_pose().Inverse(),
        border, options_.quality.min_inliers_good, options_.patches.coarse_fallback_radius_px);
    if (coarse.inliers_before_fallback >= 0)
      result->note = "coarse fallback: " + std::to_string(coarse.inliers_before_fallback) + " -> " +
                     std::to_string(coarse.matches.size()) + " inliers";
    LogVerbose("frame " + std::to_string(frame.index) + " coarse level " +
               std::to_string(options_.patches.coarse_level) + ": " + std::to_string(coarse.matched) +
               " patch matches, RANSAC " + (coarse.ok ? std::to_string(coarse.matches.size()) : "failed"));
    projected_count = coarse.projected;
    matches = coarse.matches;
    candidate = coarse.cam_from_world;
  } else {
    const std::vector<ProjectedPoint> projected =
        ProjectPoints(map_, TrackingSet(), *cam_from_world, camera, border);
    projected_count = static_cast<int>(projected.size());
    const double radius = pass == 0 ? options_.patches.coarse_radius_px : options_.patches.fine_radius_px;
    matches = AssociateByPatches(map_, projected, frame.image[0], corners, grid, radius,
                                 options_.patches.max_mean_zmssd);
  }
  result->time.associate += watch.Seconds();
  watch.Restart();
  std::vector<Correspondence2d3d> correspondences;
  for (const Association& a : matches)
    correspondences.push_back({map_.point(a.id).position_in_world, a.pixel});
  const PoseRefinementSummary summary = RefinePose(camera, correspondences, options_.pose, &candidate);
  result->time.refine += watch.Seconds();
  LogVerbose("frame " + std::to_string(frame.index) + " pass " + std::to_string(pass) + ": " +
             std::to_string(projected_count) + " projected, " + std::to_string(matches.size()) +
             " matched, " + std::to_string(summary.num_inliers) + " inliers, sigma " +
             std::to_string(summary.sigma_px) + (summary.success ? "" : " (failed)"));
  // A failed pass keeps what an earlier pass found (the fine pass may fail on blur). A coarse
  // RANSAC pose whose refinement was rejected (sigma too high, e.g. SURF on a blurred turn)
  // still seeds the fine search, whose own refinement then decides.
  if (!summary.success) {
    if (pass == 0 && options_.patches.coarse != "patch" && !matches.empty()) *cam_from_world = candidate;
    return false;
  }
  *cam_from_world = candidate;
  result->attempted = projected_count;
  result->found = static_cast<int>(matches.size());
  result->inliers = summary.num_inliers;
  result->sigma_px = summary.sigma_px;
  inliers->clear();
  for (size_t i = 0; i < matches.size(); ++i) {
    if (summary.inlier[i]) inliers->push_back(matches[i]);
  }
  return true;
}

void Tracker::Track(const StereoFrame& frame, const Rigid3d& world_from_predicted, FrameResult* result,
                    std::vector<Association>* inliers) {
  const PinholeCamera& camera = map_.rig().left;
  std::vector<Eigen::Vector2d> corners = CornerPixels(frame.corners[0]);
  PointGrid grid(corners, camera.width, camera.height);
  const TrackPassFrame f{std::move(corners), std::move(grid), 0.5 * options_.patches.patch_size + 1.0};
  Rigid3d cam_from_world = world_from_predicted.Inverse();
  bool refined = false;
  result->coarse_skipped = false;
  if (options_.patches.coarse_when == "fine_fails" && options_.patches.coarse != "patch") {
    // PTAM runs its coarse stage only when the motion is large (Klein & Murray 2007, §5.1),
    // the thesis tracks by the fine search from the motion model alone (§4.2.2): the fine pass
    // from the prediction first, and the coarse pass only when that is not good tracking.
    FrameResult fine = *result;
    std::vector<Association> fine_inliers;
    Rigid3d fine_pose = cam_from_world;
    if (TrackPass(frame, 1, f, &fine_pose, &fine, &fine_inliers) &&
        AssessTracking(fine.attempted, fine.inliers, options_.quality) == TrackingQuality::kGood) {
      *result = std::move(fine);
      *inliers = std::move(fine_inliers);
      cam_from_world = fine_pose;
      refined = true;
      result->coarse_skipped = true;
    } else {
      result->time = fine.time;  // the attempt's time counts
    }
  }
  if (!refined) {
    // Coarse, then fine around the coarse pose; either pass's success tracks the frame.
    for (int pass = 0; pass < 2; ++pass)
      refined = TrackPass(frame, pass, f, &cam_from_world, result, inliers) || refined;
  }
  if (!refined) {
    result->attempted =
        static_cast<int>(ProjectPoints(map_, TrackingSet(), cam_from_world, camera, f.border).size());
  }
  result->quality =
      refined ? AssessTracking(result->attempted, result->inliers, options_.quality) : TrackingQuality::kLost;
  result->world_from_left = refined ? cam_from_world.Inverse() : world_from_predicted;
}

void Tracker::AddKeyframe(const StereoFrame& given, const std::vector<Association>& tracked,
                          FrameResult* result, bool make_points) {
  // The map changes from here on. The frame was tracked on the map before that BA: its pose
  // moves with the BA's keyframe, as the motion model's last pose does, and the points the BA
  // removed as outliers leave its inliers.
  std::vector<Association> kept;
  const bool ba_applied = FinishPendingBa(&result->time.local_ba, &result->world_from_left);
  if (ba_applied) {
    for (const Association& a : tracked) {
      if (map_.HasPoint(a.id)) kept.push_back(a);
    }
  }
  const std::vector<Association>& inliers = ba_applied ? kept : tracked;
  Stopwatch watch;
  StereoFrame storage;
  const StereoFrame& frame = WithRightImage(given, &storage);
  Keyframe kf;
  kf.frame_index = frame.index;
  kf.timestamp = frame.timestamp;
  kf.world_from_left = result->world_from_left;
  const KeyframeId id = map_.AddKeyframe(kf);
  result->tracked_world_from_left = result->world_from_left;
  const bool descriptors = options_.map_points.described();
  const KeyframeFeatures features = DescribeKeyframe(frame, descriptors, options_.map_points.surf_scale);
  // A loop is closed before the keyframe re-observes and makes points: at its corrected pose
  // the old place's points are re-observed instead of being made again (map reuse).
  if (loop_closing_) {
    StoreKeyframeFeatures(id, features);
    OfferToLoopClosing(id, false, result);
  }
  const ReobservationSummary reobserved =
      ReobserveInKeyframe(features, id, inliers, TrackingSet(), options_.reobservation, descriptors,
                          frame.image[0], options_.patches.patch_size, &map_);
  std::vector<Eigen::Vector2d> occupied;
  for (MapPointId p : map_.PointsObservedBy(id)) {
    for (const Observation& o : map_.point(p).observations) {
      if (o.keyframe == id && o.camera == CameraSide::kLeft) occupied.push_back(o.pixel);
    }
  }
  // A revisit keyframe (made for its loop on mapped ground): a corner no old point matched
  // would mostly make a copy of an old point the re-observation missed.
  const NewPointsSummary created =
      make_points ? CreateStereoPoints(frame, features, id, occupied, options_.map_points,
                                       options_.patches.patch_size, &map_)
                  : NewPointsSummary();
  LogVerbose("frame " + std::to_string(frame.index) + ": keyframe, " + std::to_string(created.candidates) +
             " free corners, " + std::to_string(created.stereo_matches) + " stereo matches, " +
             std::to_string(created.created) + " new points; re-observed " +
             std::to_string(reobserved.surf_matches) + " by SURF (median " +
             std::to_string(reobserved.median_surf_px) + " px), " + std::to_string(reobserved.patch_matches) +
             " by patches (median " + std::to_string(reobserved.median_patch_px) + " px)" +
             (reobserved.patches_used ? "" : ", patches rejected"));
  if (!loop_closing_) StoreKeyframeFeatures(id, features);
  if (options_.patches.coarse == "pyramid") coarse_patches_.AddKeyframe(id, frame.image[0]);
  tracking_set_valid_ = false;
  revisit_origin_ = result->world_from_left.translation;
  result->keyframe = true;
  result->new_points = created.created;
  result->reobserved = reobserved.observations_added;
  if (!reobserved.patches_used) result->note = "patch re-observations rejected (Fig. 5.5)";
  result->time.map_building += watch.Seconds();

  watch.Restart();
  if (hook_) hook_->OnKeyframe(id, &map_);
  LocalBaConfig config = SelectLocalWindow(map_, options_.local_ba.window_keyframes);
  for (KeyframeId a : anchors_) {
    if (config.free_keyframes.erase(a)) config.fixed_keyframes.insert(a);
  }
  if (hook_) hook_->AddFactors(map_, &config);
  const LocalBaOptions ba = result->status == FrameStatus::kRelocalized
                                ? RelocalizedKeyframeBa(options_.local_ba, result->sigma_px)
                                : options_.local_ba;
  if (options_.local_ba_defer_frames > 0) {
    // The keyframe's result is pushed next (Finish): results_.size() is its index. One solver
    // thread: the tracker has the other core.
    auto job = std::make_shared<LocalBaJob>(config, ba, map_);
    PendingBa pending;
    pending.job = std::async(std::launch::async, [job]() {
                    job->Solve(1);
                    return std::shared_ptr<const LocalBaJob>(job);
                  }).share();
    pending.keyframe = id;
    pending.result_index = results_.size();
    pending.apply_before_result = results_.size() + options_.local_ba_defer_frames;
    pending.world_from_keyframe_before = map_.keyframe(id).world_from_left;
    pending_ba_ = std::move(pending);
    result->time.local_ba += watch.Seconds();
    return;
  }
  // One solver thread whatever frame.threads says: split over this machine's two cores the solve
  // was slower than on one (bicocca 32.4 against 27.3 ms a keyframe, KITTI 33.6 against 29.0;
  // each iteration's Jacobians and blocks cross between the cores' caches), the same bytes.
  ba_summaries_.push_back(RunLocalBundleAdjustment(config, ba, &map_, 1));
  result->world_from_left = map_.keyframe(id).world_from_left;
  motion_.ReplaceLastPose(result->world_from_left);
  tracking_set_valid_ = false;
  result->time.local_ba += watch.Seconds();
}

bool Tracker::FinishPendingBa(double* seconds, Rigid3d* world_from_tracked) {
  if (!pending_ba_) return false;
  const Stopwatch watch;
  const PendingBa pending = std::move(*pending_ba_);
  pending_ba_.reset();
  ba_summaries_.push_back(pending.job.get()->Apply(&map_));
  const Rigid3d& world_from_keyframe = map_.keyframe(pending.keyframe).world_from_left;
  results_[pending.result_index].world_from_left = world_from_keyframe;
  // The frames tracked since keep their pose relative to the keyframe (as AnchoredPose does).
  const Rigid3d after_from_before = world_from_keyframe * pending.world_from_keyframe_before.Inverse();
  motion_.ReplaceLastPose(after_from_before * motion_.last_pose());
  if (world_from_tracked) *world_from_tracked = after_from_before * *world_from_tracked;
  tracking_set_valid_ = false;
  *seconds += watch.Seconds();
  return true;
}

const FrameResult& Tracker::ProcessFrame(const StereoFrame& frame) {
  FrameResult result;
  result.index = frame.index;
  result.timestamp = frame.timestamp;
  if (pending_ba_ && results_.size() >= pending_ba_->apply_before_result)
    FinishPendingBa(&result.time.local_ba);
  if (have_last_time_ && !(frame.timestamp > last_time_)) {
    result.status = FrameStatus::kSkipped;
    result.note = "timestamp not after the previous frame's (out of order or duplicate)";
    return Finish(result);
  }
  have_last_time_ = true;
  last_time_ = frame.timestamp;
  Stopwatch watch;
  const SmallBlurryImage sbi(frame.image[0], options_.sbi);

  if (!have_map_) {
    have_map_ = StartMap(frame, Rigid3d(), &result);
    result.status = have_map_ ? FrameStatus::kInitialized : FrameStatus::kLost;
    result.quality = have_map_ ? TrackingQuality::kGood : TrackingQuality::kLost;
    if (have_map_) {
      motion_.Update(frame.timestamp, result.world_from_left);
      last_sbi_ = sbi;
    }
    return Finish(result);
  }

  Rigid3d predicted = motion_.Predict(frame.timestamp);
  if (options_.rotation_prealignment && !last_sbi_.empty()) {
    const Se2Alignment a = AlignSmallBlurryImages(last_sbi_, sbi, options_.sbi.max_iterations);
    if (a.ok) {
      // world_from_cur = world_from_prev * prev_from_cur; the SBI gives cur_from_prev's rotation.
      const Eigen::Matrix3d cur_from_prev = RotationFromAlignment(a, last_sbi_, map_.rig().left);
      predicted.rotation =
          Eigen::Quaterniond(motion_.last_pose().rotation.toRotationMatrix() * cur_from_prev.transpose());
    }
  }
  if (hook_) hook_->Predict(motion_.last_timestamp(), motion_.last_pose(), frame.timestamp, &predicted);
  if (map_reuse_) {
    UpdateReuseKeyframes(predicted);
    ++map_reuse_frames_;
  }
  result.time.predict = watch.Seconds();

  std::vector<Association> inliers;
  Track(frame, predicted, &result, &inliers);
  Rigid3d hook_pose;
  if (hook_ && hook_->Fallback(motion_.last_timestamp(), motion_.last_pose(), frame.timestamp,
                               result.quality == TrackingQuality::kLost ? 0 : result.inliers, &hook_pose)) {
    result.world_from_left = hook_pose;
    last_sbi_ = sbi;
    return FinishOnHookPose(frame, inliers, result);
  }
  bool relocalized = false;
  if (result.quality == TrackingQuality::kLost) {
    ++consecutive_lost_;
    result.status = FrameStatus::kLost;
    relocalized = relocalization_ && TryRelocalize(frame, &result, &inliers);
  }
  if (result.quality == TrackingQuality::kLost) {
    if (consecutive_lost_ >= options_.lost_frames_before_reinit) {
      FrameResult restart = result;
      if (StartMap(frame, predicted, &restart)) {
        result = restart;
        result.status = FrameStatus::kReinitialized;
        // The new anchor's pose: the prediction, unless the loop-closing hook moved it.
        result.world_from_left = map_.keyframe(*anchors_.rbegin()).world_from_left;
        predicted = result.world_from_left;
        result.note = "re-initialized after " + std::to_string(consecutive_lost_) + " lost frames";
        consecutive_lost_ = 0;
        motion_.Update(frame.timestamp, predicted);
        last_sbi_ = sbi;
      } else {
        result.note = restart.note;
      }
    }
    return Finish(result);
  }
  consecutive_lost_ = 0;
  result.status = relocalized ? FrameStatus::kRelocalized : FrameStatus::kTracked;
  if (relocalized) motion_.Reset();  // no velocity across the gap
  motion_.Update(frame.timestamp, result.world_from_left);
  last_sbi_ = sbi;

  std::vector<Eigen::Vector2d> found;
  for (const Association& a : inliers) found.push_back(a.pixel);
  double distance = 0.0, rotation = 0.0;
  NearestKeyframe(result.world_from_left, &distance, &rotation);
  const KeyframeDecision decision =
      DecideKeyframe(found, CornerPixels(frame.corners[0]), map_.rig().left.width, map_.rig().left.height,
                     distance, rotation, options_.keyframes);
  if (decision.add || relocalized) {
    AddKeyframe(frame, inliers, &result);
    if (relocalized) TrackAround(relocalized_against_);  // the keyframe reset the tracking set
  } else if (RevisitQueryDue(result.world_from_left)) {
    RevisitQuery(frame, inliers, &result);
  }
  return Finish(result);
}

const FrameResult& Tracker::FinishOnHookPose(const StereoFrame& frame,
                                             const std::vector<Association>& inliers, FrameResult result) {
  consecutive_lost_ = 0;
  result.status = FrameStatus::kOdometry;
  motion_.Update(frame.timestamp, result.world_from_left);
  double distance = 0.0, rotation = 0.0;
  NearestKeyframe(result.world_from_left, &distance, &rotation);
  if (NavigationKeyframeDue(distance, rotation, options_.keyframes)) AddKeyframe(frame, inliers, &result);
  return Finish(result);
}

const FrameResult& Tracker::Finish(FrameResult result) {
  if (!result.keyframe ||
      (result.status != FrameStatus::kTracked && result.status != FrameStatus::kOdometry &&
       result.status != FrameStatus::kRelocalized))
    result.tracked_world_from_left = result.world_from_left;
  const KeyframeId reference = ReferenceKeyframe(result.world_from_left);
  if (reference.valid() && result.status != FrameStatus::kSkipped) {
    result.reference_keyframe = reference;
    result.reference_from_left = map_.keyframe(reference).world_from_left.Inverse() * result.world_from_left;
  }
  results_.push_back(std::move(result));
  return results_.back();
}

Rigid3d Tracker::AnchoredPose(const FrameResult& result) const {
  if (!result.reference_keyframe.valid() || !map_.HasKeyframe(result.reference_keyframe))
    return result.world_from_left;
  return map_.keyframe(result.reference_keyframe).world_from_left * result.reference_from_left;
}

}  // namespace vismap::frontend
