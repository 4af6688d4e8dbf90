// Two-view triangulation (thesis §3.3.1): the linear solution of Eq. 3.8 followed by a
// Gauss-Newton refinement of the reprojection error in both images, and the checks that
// decide whether a stereo point is usable (in front of both cameras, enough parallax,
// small reprojection error).
#pragma once

#include <Eigen/Core>
#include <string>

#include "pipeline/core/geometry.h"
#include "pipeline/frontend/map.h"

namespace vismap::frontend {

// Eq. 3.8 on normalized image coordinates: X is the right singular vector of the 4x4 system
// with the smallest singular value. Returns the dehomogenized point in world coordinates.
// *ok is false when the point is at infinity (w ~ 0).
Eigen::Vector3d TriangulateLinear(const Eigen::Matrix<double, 3, 4>& cam1_from_world,
                                  const Eigen::Vector2d& normalized1,
                                  const Eigen::Matrix<double, 3, 4>& cam2_from_world,
                                  const Eigen::Vector2d& normalized2, bool* ok);

// Gauss-Newton on the summed squared reprojection error (normalized coordinates, each view
// weighted by its focal length so the cost is in pixels^2). Returns the refined point.
Eigen::Vector3d RefineTriangulation(const Rigid3d& cam1_from_world, const Eigen::Vector2d& normalized1,
                                    double focal1, const Rigid3d& cam2_from_world,
                                    const Eigen::Vector2d& normalized2, double focal2,
                                    const Eigen::Vector3d& initial_point, int iterations);

struct TriangulationOptions {
  double min_depth_m = 0.1;          // in front of both cameras by at least this
  double max_depth_m = 60.0;         // farther points carry no depth information
  double min_parallax_deg = 0.25;    // angle between the two rays at the point
  double max_reprojection_px = 2.0;  // in either image after refinement
  int refine_iterations = 5;
  bool Check(std::string* error) const;
};

struct StereoTriangulation {
  bool ok = false;
  Eigen::Vector3d point_in_left = Eigen::Vector3d::Zero();
  double depth_m = 0.0;  // z in the left camera
  double parallax_deg = 0.0;
  double reprojection_px = 0.0;  // the larger of the two images
  const char* reject_reason = "";
};

// Triangulates measured (distorted) pixels of the left and right image of the rig.
StereoTriangulation TriangulateStereo(const StereoRig& rig, const Eigen::Vector2d& pixel_left,
                                      const Eigen::Vector2d& pixel_right,
                                      const TriangulationOptions& options);

}  // namespace vismap::frontend
