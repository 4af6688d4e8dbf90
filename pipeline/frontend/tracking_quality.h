// The tracking-quality measure and the lost state (PTAM's "good / dodgy / lost", after
// Klein & Murray 2007 §5): the share of attempted map points that were found and survived
// the robust pose refinement, and their absolute number.
#pragma once

#include <string>

namespace vismap::frontend {

enum class TrackingQuality { kGood, kPoor, kLost };
const char* TrackingQualityName(TrackingQuality quality);

struct TrackingQualityOptions {
  int min_inliers_good = 40;     // fewer inliers than this is at best kPoor
  double min_ratio_good = 0.30;  // inliers / attempted
  int min_inliers_tracked = 12;  // fewer: kLost (the pose is not trusted)
  double min_ratio_tracked = 0.10;
  bool Check(std::string* error) const;
};

// attempted: map points predicted inside the image; inliers: those kept by the refinement.
TrackingQuality AssessTracking(int attempted, int inliers, const TrackingQualityOptions& options);

}  // namespace vismap::frontend
