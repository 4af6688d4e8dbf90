#include "pipeline/core/rigid_json.h"

#include <cmath>
#include <vector>

namespace vismap {

Rigid3d ReadRigid(JsonFields fields) {
  std::vector<double> t = {0, 0, 0}, q = {0, 0, 0, 1};
  fields.Read("translation", &t);
  fields.Read("quaternion_xyzw", &q);
  fields.Finish();
  if (t.size() != 3) fields.Fail("translation", "expected 3 numbers");
  if (q.size() != 4) fields.Fail("quaternion_xyzw", "expected 4 numbers");
  const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  if (std::abs(quat.norm() - 1.0) > 1e-3) fields.Fail("quaternion_xyzw", "is not a unit quaternion");
  return Rigid3d(quat, Eigen::Vector3d(t[0], t[1], t[2]));
}

Json WriteRigid(const Rigid3d& transform) {
  const Eigen::Quaterniond& q = transform.rotation;
  return Json{
      {"translation", {transform.translation.x(), transform.translation.y(), transform.translation.z()}},
      {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}

}  // namespace vismap
