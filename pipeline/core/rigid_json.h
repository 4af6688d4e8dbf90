// A rigid transform in JSON, as descriptors and evaluation configs write it:
// {"translation": [x, y, z], "quaternion_xyzw": [x, y, z, w]} (both optional, identity by default).
#pragma once

#include "pipeline/core/config.h"
#include "pipeline/core/geometry.h"

namespace vismap {

// InputError naming the key when a field has the wrong length or the quaternion is not unit.
Rigid3d ReadRigid(JsonFields fields);
Json WriteRigid(const Rigid3d& transform);

}  // namespace vismap
