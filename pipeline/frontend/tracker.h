// The single-threaded, deterministic PTAM-style front-end (thesis Fig. 5.1): initialize from
// the first stereo pair (§5.2), then per frame predict (motion model + rotation
// pre-alignment, §4.2.1), associate map points by patches and refine the pose robustly
// (§4.2.2) in a coarse and a fine pass, judge the tracking quality, and when the robot
// explores add a stereo keyframe, re-observe and create map points (§5.3) and run local BA.
//
// Lost frames are marked and keep the predicted pose out of the trajectory; after
// `lost_frames_before_reinit` of them in a row a fresh stereo keyframe at the predicted pose
// continues the map (its first BA keeps it fixed). Frames whose timestamp is not after the
// last processed one are skipped and reported.
//
// A TrackerHook (tracker_hook.h; odometry in pipeline/fusion) may replace the prediction,
// give the pose of a frame with too few visual inliers ("odometry" frames: a keyframe still
// after the navigation distance or rotation, no re-initialization), add points for a new
// keyframe and add factors to its local BA.
//
// A RelocalizationHook (relocalization_hook.h; the vocabulary tree in pipeline/loop) is asked
// for every lost frame that no TrackerHook fallback took, before any re-initialization: when it
// localizes the frame and tracking at that pose succeeds, the frame is "relocalized" and the
// track goes on in the same gauge; the frame becomes a keyframe at once, whose local BA
// corrects it against the old keyframes' points (tracker_relocalization.cc).
//
// A LoopClosingHook (loop_closing_hook.h; the vocabulary tree in pipeline/loop) is offered
// every new keyframe before its local BA: when it closes a loop (and has corrected the map),
// the tracking set is from then on the points of the keyframes nearest to the current pose
// instead of the last ones (map reuse, thesis §6.8; tracker_map_reuse.cc), until a
// re-initialization starts a new gauge.
#pragma once

#include <future>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "pipeline/frontend/association.h"
#include "pipeline/frontend/coarse_patch_search.h"
#include "pipeline/frontend/frame.h"
#include "pipeline/frontend/local_ba.h"
#include "pipeline/frontend/loop_closing_hook.h"
#include "pipeline/frontend/map.h"
#include "pipeline/frontend/map_builder.h"
#include "pipeline/frontend/motion_model.h"
#include "pipeline/frontend/relocalization_hook.h"
#include "pipeline/frontend/small_blurry_image.h"
#include "pipeline/frontend/tracker_hook.h"
#include "pipeline/frontend/tracker_options.h"

namespace vismap::frontend {

// kOdometry: the pose came from the hook (too few visual inliers). kRelocalized: lost, then
// localized by the RelocalizationHook and tracked at that pose (same gauge).
enum class FrameStatus { kInitialized, kTracked, kLost, kReinitialized, kSkipped, kOdometry, kRelocalized };
const char* FrameStatusName(FrameStatus status);

// Wall time of each sub-step of one frame, seconds (Fig. 6.20 / 6.21).
struct FrameTimings {
  double predict = 0.0;       // motion model + small blurry image
  double associate = 0.0;     // projection + patch search (both passes)
  double refine = 0.0;        // robust pose refinement (both passes)
  double map_building = 0.0;  // keyframe features, re-observation, new points
  double local_ba = 0.0;
};

struct FrameResult {
  int index = 0;
  double timestamp = 0.0;
  FrameStatus status = FrameStatus::kLost;
  TrackingQuality quality = TrackingQuality::kLost;
  Rigid3d world_from_left;          // the pose after this frame's BA (the prediction when lost)
  Rigid3d tracked_world_from_left;  // the pose as tracked, before any BA
  bool keyframe = false;
  int attempted = 0;  // map points predicted inside the image
  int found = 0;      // associated by patches (fine pass)
  int inliers = 0;    // kept by the refinement
  double sigma_px = 0.0;
  int new_points = 0;
  int reobserved = 0;
  std::string note;
  FrameTimings time;
  bool coarse_skipped = false;  // tracked by the fine pass alone (coarse_when "fine_fails")
  // The keyframe this frame was tracked against (the newest at the time) and the frame's pose
  // relative to it, so the per-frame trajectory can follow that keyframe's later BA updates.
  KeyframeId reference_keyframe;
  Rigid3d reference_from_left;
};

class Tracker {
 public:
  Tracker(StereoRig rig, TrackerOptions options);

  // Not owned; null (the default) = vision only.
  void SetHook(TrackerHook* hook) { hook_ = hook; }
  // Not owned; null (the default) = a lost track re-initializes as before.
  void SetRelocalizationHook(RelocalizationHook* hook) { relocalization_ = hook; }
  // Not owned; null (the default) = no online loop closing, the tracking set is always the
  // last keyframes' points.
  void SetLoopClosingHook(LoopClosingHook* hook, MapReuseOptions reuse) {
    loop_closing_ = hook;
    reuse_options_ = reuse;
  }

  const FrameResult& ProcessFrame(const StereoFrame& frame);
  // Whether a frame at `timestamp` would be a keyframe by distance or rotation: the motion
  // model's pose then against its nearest keyframe (NavigationKeyframeDue). A guess, for making a
  // frame's keyframe inputs ahead (keyframe_inputs_ahead.h); it decides nothing.
  bool KeyframeDueAt(double timestamp) const;
  // With track.local_ba.defer_frames > 0 the last keyframe's local BA may still be solving
  // beside the tracker: this waits for it and applies it. Call after the last frame, before
  // reading map(), results() or local_ba_summaries(); harmless otherwise. Returns the seconds
  // it took (waiting included).
  double FinishPendingWork() {
    double seconds = 0.0;
    FinishPendingBa(&seconds);
    return seconds;
  }
  // The per-frame pose after all BA so far: the reference keyframe's current pose composed
  // with the relative pose at tracking time.
  Rigid3d AnchoredPose(const FrameResult& result) const;

  const Map& map() const { return map_; }
  // Moves the map out, for a later stage in the same process; the tracker is done with then
  // (call FinishPendingWork first).
  Map TakeMap() { return std::move(map_); }
  const std::vector<FrameResult>& results() const { return results_; }
  const std::vector<LocalBaSummary>& local_ba_summaries() const { return ba_summaries_; }
  // The keyframes whose pose defines a gauge (the first, and each re-initialization).
  const std::set<KeyframeId>& anchors() const { return anchors_; }
  // Loops the LoopClosingHook closed, and frames tracked with the nearest keyframes' points.
  int loops_closed() const { return loops_closed_; }
  int map_reuse_frames() const { return map_reuse_frames_; }
  // Keyframes made for a loop a revisit query found (map reuse).
  int revisit_keyframes() const { return revisit_keyframes_; }

 private:
  bool StartMap(const StereoFrame& frame, const Rigid3d& world_from_predicted, FrameResult* result);
  void StoreKeyframeFeatures(KeyframeId id, const KeyframeFeatures& features);
  // One SURF coarse hypothesis: the tracking set projected with a prior pose, descriptor
  // matches within radius_px of each projection, P3P-RANSAC; `matches` are its inliers (empty,
  // and the prior kept, when RANSAC finds no pose).
  struct CoarseHypothesis {
    int projected = 0;
    Rigid3d cam_from_world;
    std::vector<Association> matches;
  };
  CoarseHypothesis CoarseBySurf(const std::vector<Eigen::Vector2d>& corners, const cv::Mat& descriptors,
                                const PointGrid& grid, const Rigid3d& prior_cam_from_world, double radius_px,
                                double border, int threads);  // threads: the frame's (the same result)
  void Track(const StereoFrame& frame, const Rigid3d& world_from_predicted, FrameResult* result,
             std::vector<struct Association>* inliers);
  // One pass of Track: 0 = coarse (patch, SURF or pyramid, per options), 1 = fine patches around
  // *cam_from_world. On success the pose, result's counts and `inliers` are the pass's; true.
  // On failure false, and a coarse pass's RANSAC pose still replaces *cam_from_world.
  struct TrackPassFrame {
    std::vector<Eigen::Vector2d> corners;  // the left corners' level-0 pixels
    PointGrid grid;                        // over `corners`
    double border;                         // px a patch needs around a projection
  };
  bool TrackPass(const StereoFrame& frame, int pass, const TrackPassFrame& f, Rigid3d* cam_from_world,
                 FrameResult* result, std::vector<struct Association>* inliers);
  // make_points false: the keyframe only re-observes (a revisit keyframe, tracker_map_reuse.cc).
  void AddKeyframe(const StereoFrame& frame, const std::vector<struct Association>& inliers,
                   FrameResult* result, bool make_points = true);
  const std::vector<MapPointId>& TrackingSet();
  // The keyframes whose points form the tracking set: the last ones, or after a loop the
  // nearest ones (tracker_map_reuse.cc).
  std::vector<KeyframeId> TrackingKeyframes() const;
  // Map reuse: the keyframes nearest to `world_from_left` (position and viewing direction)
  // become the tracking set's keyframes; the set is rebuilt when they change.
  void UpdateReuseKeyframes(const Rigid3d& world_from_left);
  // The keyframe a frame's pose is kept relative to (FrameResult::reference_keyframe): the
  // newest, or with map reuse the nearest looking the same way (the frame was tracked on the
  // old place's points, so it follows that place's later corrections); invalid without keyframes.
  KeyframeId ReferenceKeyframe(const Rigid3d& world_from_left) const;
  // Offers a new keyframe to the LoopClosingHook; on a closed loop map reuse starts and the
  // note says so. `reinitialized`: the keyframe starts a new gauge (map reuse stops unless the
  // hook closes a loop at it).
  void OfferToLoopClosing(KeyframeId id, bool reinitialized, FrameResult* result);
  // On map reuse, with revisit queries on: the camera has moved revisit_query_distance_m from
  // the last keyframe or revisit query.
  bool RevisitQueryDue(const Rigid3d& world_from_left) const;
  // Asks the LoopClosingHook whether this tracked frame would close a loop; if so it becomes a
  // keyframe without new points and the loop is closed at it (OfferToLoopClosing).
  void RevisitQuery(const StereoFrame& frame, const std::vector<struct Association>& inliers,
                    FrameResult* result);
  // Distance to the nearest keyframe's centre and the rotation [deg] to that keyframe.
  void NearestKeyframe(const Rigid3d& world_from_left, double* distance_m, double* rotation_deg) const;
  // Asks the relocalization hook for a lost frame's pose and tracks the frame there; true (and
  // `result`, `inliers` of that tracking) when both succeed (tracker_relocalization.cc).
  bool TryRelocalize(const StereoFrame& frame, FrameResult* result, std::vector<struct Association>* inliers);
  // The tracking set: the usual one plus the points of the keyframes around `match`, until the
  // next keyframe after the relocalized one (tracker_relocalization.cc).
  void TrackAround(KeyframeId match);
  // The local BA options for the keyframe a relocalized frame makes (tracker_relocalization.cc).
  static LocalBaOptions RelocalizedKeyframeBa(LocalBaOptions usual, double tracking_sigma_px);
  const FrameResult& Finish(FrameResult result);
  // Waits for the pending local BA, writes it into the map and the keyframe's result, and moves
  // the motion model's last pose and *world_from_tracked (a pose tracked on the map before it;
  // may be null) with the BA's keyframe; adds the seconds that took to *seconds. False, and
  // nothing touched, without a pending BA.
  bool FinishPendingBa(double* seconds, Rigid3d* world_from_tracked = nullptr);
  // A frame whose pose the hook gave: a keyframe after the navigation distance or rotation.
  const FrameResult& FinishOnHookPose(const StereoFrame& frame,
                                      const std::vector<struct Association>& inliers, FrameResult result);

  TrackerOptions options_;
  TrackerHook* hook_ = nullptr;
  RelocalizationHook* relocalization_ = nullptr;
  LoopClosingHook* loop_closing_ = nullptr;
  MapReuseOptions reuse_options_;
  bool map_reuse_ = false;
  std::vector<KeyframeId> reuse_keyframes_;
  int loops_closed_ = 0;
  int map_reuse_frames_ = 0;
  int revisit_keyframes_ = 0;
  Eigen::Vector3d revisit_origin_ = Eigen::Vector3d::Zero();  // the last keyframe or revisit query
  Map map_;
  DecayingVelocityModel motion_;
  CoarsePatchSearch coarse_patches_;  // the "pyramid" coarse pass (keyframe images at its level)
  SmallBlurryImage last_sbi_;
  std::set<KeyframeId> anchors_;
  std::vector<FrameResult> results_;
  std::vector<LocalBaSummary> ba_summaries_;
  std::vector<MapPointId> tracking_set_;
  bool tracking_set_valid_ = false;
  bool have_map_ = false;
  bool have_last_time_ = false;
  double last_time_ = 0.0;
  int consecutive_lost_ = 0;
  KeyframeId relocalized_against_;  // the keyframe the last relocalization matched
  // A local BA solving on another thread (track.local_ba.defer_frames > 0, PTAM's mapping
  // thread): applied before the frame `apply_before_result` of results_ is tracked, or before
  // the map changes, whichever comes first, so the bytes never depend on how fast it ran.
  struct PendingBa {
    std::shared_future<std::shared_ptr<const LocalBaJob>> job;  // shared: a copied tracker shares it
    KeyframeId keyframe;
    size_t result_index = 0;  // the keyframe's frame in results_
    size_t apply_before_result = 0;
    Rigid3d world_from_keyframe_before;  // the keyframe's pose the BA started from
  };
  std::optional<PendingBa> pending_ba_;
};

}  // namespace vismap::frontend
