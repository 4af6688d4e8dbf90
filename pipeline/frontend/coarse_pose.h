// A coarse pose from descriptor matches when the motion between frames is too large for the
// motion model (our addition for fast platforms, e.g. KITTI's 1 m a frame; the thesis robot
// moves 3-7 cm a frame): P3P in RANSAC (Fischler & Bolles 1981; Gao et al. 2003, OpenCV's
// solvePnPRansac with its fixed-seed generator, so deterministic), the pose then handed to
// the Tukey refinement.
#pragma once

#include <vector>

#include "pipeline/core/camera.h"
#include "pipeline/core/geometry.h"
#include "pipeline/frontend/pose_refinement.h"

namespace vismap::frontend {

struct CoarsePoseOptions {
  int iterations = 200;
  double threshold_px = 4.0;  // inlier reprojection error
  int min_inliers = 12;
};

// On success sets *cam_from_world and the inlier flags; false when RANSAC finds no pose with
// min_inliers inliers.
bool CoarsePoseRansac(const PinholeCamera& camera, const std::vector<Correspondence2d3d>& matches,
                      const CoarsePoseOptions& options, Rigid3d* cam_from_world, std::vector<bool>* inlier);

}  // namespace vismap::frontend
