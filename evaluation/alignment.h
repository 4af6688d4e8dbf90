// Closed-form least-squares alignment of corresponding point sets (model -> data).
//
// Umeyama, "Least-squares estimation of transformation parameters between two point
// patterns", IEEE TPAMI 13(4), 1991: with means μx, μy, variance σx² (Eq. 35), covariance
// Σxy (Eq. 38) = U D Vᵀ, S = diag(1, …, 1, det(U)det(V)) (Eq. 39/43):
//   R = U S Vᵀ (Eq. 40),  c = tr(D S) / σx² (Eq. 42),  t = μy − c R μx (Eq. 41).
// Horn (1987) gives the same rotation for c = 1. SE(2) is the 2-D case with the rotation
// about z, used by the Rawseeds toolkit (positions only, θ unused).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "pipeline/core/geometry.h"

namespace vismap {

enum class AlignmentMode { kNone, kSe2, kSe3, kSim3 };

AlignmentMode ParseAlignmentMode(const std::string& name);  // InputError on unknown names
std::string AlignmentModeName(AlignmentMode mode);

// Returns data_from_model minimizing Σ |data_i − T(model_i)|². For kSe2 only x and y are used
// and the result rotates about z (z is left unchanged). Needs >= 3 points (InputError).
Sim3d AlignPoints(const std::vector<Eigen::Vector3d>& model, const std::vector<Eigen::Vector3d>& data,
                  AlignmentMode mode);

}  // namespace vismap
