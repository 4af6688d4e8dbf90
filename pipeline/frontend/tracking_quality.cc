#include "pipeline/frontend/tracking_quality.h"

namespace vismap::frontend {

const char* TrackingQualityName(TrackingQuality quality) {
  switch (quality) {
    case TrackingQuality::kGood:
      return "good";
    case TrackingQuality::kPoor:
      return "poor";
    case TrackingQuality::kLost:
      return "lost";
  }
  return "?";
}

bool TrackingQualityOptions::Check(std::string* error) const {
  if (min_inliers_tracked < 3 || min_inliers_good < min_inliers_tracked) {
    *error = "tracking quality: need 3 <= min_inliers_tracked <= min_inliers_good";
    return false;
  }
  if (!(min_ratio_tracked >= 0.0) || !(min_ratio_good >= min_ratio_tracked) || min_ratio_good > 1.0) {
    *error = "tracking quality: need 0 <= min_ratio_tracked <= min_ratio_good <= 1";
    return false;
  }
  return true;
}

TrackingQuality AssessTracking(int attempted, int inliers, const TrackingQualityOptions& options) {
  const double ratio = attempted > 0 ? static_cast<double>(inliers) / attempted : 0.0;
  if (inliers < options.min_inliers_tracked || ratio < options.min_ratio_tracked)
    return TrackingQuality::kLost;
  if (inliers < options.min_inliers_good || ratio < options.min_ratio_good) return TrackingQuality::kPoor;
  return TrackingQuality::kGood;
}

}  // namespace vismap::frontend
