// Relocalization as the tracker sees it (thesis §4.3, the "wake-up" problem): when a frame is
// lost, something that knows the map's appearance (a vocabulary tree and an image database:
// pipeline/loop/tracker_relocalizer.h) is asked for the frame's pose in the map's gauge, so the
// track resumes there instead of re-initializing a new gauge. The front-end does not know how
// it is done; the track stage hands the hook to the Tracker when the variant enables it.
//
//   tracker.SetRelocalizationHook(&relocalizer);
//   // every keyframe, as it is made (left keypoints and SURF rows stored): OnKeyframe(map, id)
//   // a lost frame (visual tracking failed and no TrackerHook fallback took it):
//   //   RelocalizationAnswer a = hook->Relocalize(map, left_pixels, left_surf_rows);
//   //   a.localized: the tracker tracks the frame again at a.world_from_left (its own check)
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pipeline/core/geometry.h"
#include "pipeline/frontend/map.h"

namespace vismap::frontend {

struct RelocalizationAnswer {
  bool localized = false;
  Rigid3d world_from_left;  // the frame's left camera in the map's world
  KeyframeId keyframe;      // the keyframe it was localized against
  int inliers = 0;          // pose inliers against that keyframe's points
  std::string note;         // why not localized
};

class RelocalizationHook {
 public:
  virtual ~RelocalizationHook() = default;

  // A keyframe was added (the map start, a re-initialization or a tracked keyframe); its left
  // keypoints and descriptors are in map.keyframe(id).features[kLeft]. Called in creation order.
  virtual void OnKeyframe(const Map& map, KeyframeId keyframe) = 0;

  // A lost frame's left image: its corners (distorted pixels) and their SURF rows (one per
  // corner, CV_32F). Deterministic for the same map and calls.
  virtual RelocalizationAnswer Relocalize(const Map& map, const std::vector<Eigen::Vector2d>& left_pixels,
                                          const cv::Mat& left_descriptors) = 0;
};

}  // namespace vismap::frontend
