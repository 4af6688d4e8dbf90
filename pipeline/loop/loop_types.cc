#include "pipeline/loop/loop_types.h"

#include <cmath>
#include <filesystem>

#include "pipeline/core/artifact.h"
#include "pipeline/core/config.h"
#include "pipeline/core/errors.h"

namespace vismap::loop {

namespace {

Json PoseToJson(const Rigid3d& pose) {
  const Eigen::Quaterniond& q = pose.rotation;
  const Eigen::Vector3d& t = pose.translation;
  return Json::array({t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
}

}  // namespace

void WriteLoopsFile(const std::string& path, const std::vector<AcceptedLoop>& loops) {
  Json list = Json::array();
  for (const AcceptedLoop& loop : loops) {
    Json matches = Json::array();
    for (const auto& [keypoint, point] : loop.inlier_matches)
      matches.push_back(Json::array({keypoint, point.value}));
    list.push_back({{"query", loop.query.value},
                    {"match", loop.match.value},
                    {"score", loop.score},
                    {"surf_matches", loop.surf_matches},
                    {"inliers", loop.inliers},
                    {"match_from_query", PoseToJson(loop.match_from_query)},
                    {"inlier_matches", matches}});
  }
  WriteJsonFile(path, Json{{"format_version", kLoopsFileVersion}, {"loops", list}});
}

std::vector<AcceptedLoop> ReadLoopsFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    ThrowInputError(path, 0, "no loops file (run the loops stage first)");
  const Json root = ReadJsonFile(path);
  if (!root.is_object() || !root.contains("format_version") || !root["format_version"].is_number_integer() ||
      root["format_version"].get<int>() != kLoopsFileVersion) {
    ThrowInputError(path, 0, "not a loops file of format_version " + std::to_string(kLoopsFileVersion));
  }
  if (!root.contains("loops") || !root["loops"].is_array())
    ThrowInputError(path, 0, "key 'loops': not an array");
  std::vector<AcceptedLoop> loops;
  const Json& list = root["loops"];
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = "loops[" + std::to_string(i) + "]";
    const Json& entry = list[i];
    // get<int64_t>() of a floating-point value out of range is undefined behaviour
    // (docs/fuzzing.md): integers are type-checked first.
    auto integer = [&](const Json& value, const std::string& key) {
      if (!value.is_number_integer()) ThrowInputError(path, 0, where + "." + key + ": expected an integer");
      return value.get<int64_t>();
    };
    try {
      AcceptedLoop loop;
      loop.query = frontend::KeyframeId(integer(entry.at("query"), "query"));
      loop.match = frontend::KeyframeId(integer(entry.at("match"), "match"));
      loop.score = entry.at("score").get<double>();
      loop.surf_matches = static_cast<int>(integer(entry.at("surf_matches"), "surf_matches"));
      loop.inliers = static_cast<int>(integer(entry.at("inliers"), "inliers"));
      const std::vector<double> pose = entry.at("match_from_query").get<std::vector<double>>();
      if (pose.size() != 7) ThrowInputError(path, 0, where + ".match_from_query: expected 7 numbers");
      for (double v : pose) {
        if (!std::isfinite(v)) ThrowInputError(path, 0, where + ".match_from_query: not finite");
      }
      const Eigen::Quaterniond q(pose[6], pose[3], pose[4], pose[5]);
      if (std::abs(q.norm() - 1.0) > 1e-6)
        ThrowInputError(path, 0, where + ".match_from_query: not a unit quaternion");
      loop.match_from_query = Rigid3d(q, Eigen::Vector3d(pose[0], pose[1], pose[2]));
      for (const Json& pair : entry.at("inlier_matches")) {
        if (!pair.is_array() || pair.size() != 2) ThrowInputError(path, 0, where + ".inlier_matches: expected pairs");
        loop.inlier_matches.emplace_back(static_cast<int>(integer(pair[0], "inlier_matches")),
                                         frontend::MapPointId(integer(pair[1], "inlier_matches")));
      }
      if (!loop.query.valid() || !loop.match.valid())
        ThrowInputError(path, 0, where + ": negative keyframe id");
      loops.push_back(std::move(loop));
    } catch (const Json::exception& e) {
      ThrowInputError(path, 0, where + ": " + e.what());
    }
  }
  return loops;
}

}  // namespace vismap::loop
