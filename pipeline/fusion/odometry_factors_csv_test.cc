// local_ba/odometry_factors.csv read back for the full-loop BA: the factors round-trip through
// the file, are joined to the map by frame index (map.bin numbers keyframes densely, the
// tracker does not), and a bad file is one InputError naming the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <vector>

#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/frontend/test_scene.h"
#include "pipeline/fusion/fusion_run.h"
#include "tests/test_data.h"

namespace vismap::fusion {
namespace {

frontend::Map MapWithKeyframesAt(const std::vector<int>& frame_indices) {
  frontend::Map map(frontend::testing::MakeRig());
  for (int index : frame_indices) {
    frontend::Keyframe kf;
    kf.frame_index = index;
    kf.timestamp = 0.1 * index;
    map.AddKeyframe(kf);
  }
  return map;
}

frontend::RelativePoseFactor Factor(int64_t a, int64_t b, double x) {
  frontend::RelativePoseFactor f;
  f.a = frontend::KeyframeId(a);
  f.b = frontend::KeyframeId(b);
  f.a_from_b = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * x, Eigen::Vector3d::UnitY())),
                       Eigen::Vector3d(0.01 * x, -0.02, 0.4 * x));
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) f.sqrt_information(r, c) = 10.0 * x + r - 0.5 * c;
  }
  return f;
}

TEST(OdometryFactorsCsv, RoundTripJoinedByFrameIndex) {
  // The tracker's ids: keyframe 0 at frame 0 was dropped from the map later, so frames 10, 20,
  // 30 are keyframes 1, 2, 3 there but 0, 1, 2 in the map.bin the full BA reads.
  const frontend::Map tracker_map = MapWithKeyframesAt({0, 10, 20, 30});
  const frontend::Map full_ba_map = MapWithKeyframesAt({10, 20, 30});
  const std::vector<frontend::RelativePoseFactor> written = {Factor(1, 2, 1.0), Factor(2, 3, 2.0)};
  const std::string path = testing::ScratchDir("csv") + "/odometry_factors.csv";
  AtomicWriteFile(path, OdometryFactorsCsv(written, tracker_map));
  const std::vector<frontend::RelativePoseFactor> read = ReadOdometryFactorsCsv(path, full_ba_map);
  ASSERT_EQ(read.size(), 2u);
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].a.value, written[i].a.value - 1);
    EXPECT_EQ(read[i].b.value, written[i].b.value - 1);
    EXPECT_EQ(full_ba_map.keyframe(read[i].a).frame_index, tracker_map.keyframe(written[i].a).frame_index);
    EXPECT_NEAR((read[i].a_from_b.translation - written[i].a_from_b.translation).norm(), 0.0, 1e-15);
    EXPECT_NEAR(read[i].a_from_b.rotation.angularDistance(written[i].a_from_b.rotation), 0.0, 1e-12);
    EXPECT_EQ(read[i].sqrt_information, written[i].sqrt_information);  // %.17g round-trips exactly
  }
}

TEST(OdometryFactorsCsv, BadFilesNameTheLine) {
  const frontend::Map map = MapWithKeyframesAt({10, 20, 30});
  const std::string dir = testing::ScratchDir("bad");
  const std::string good = OdometryFactorsCsv({Factor(0, 1, 1.0)}, map);
  const std::string header = good.substr(0, good.find('\n') + 1);
  const std::string row = good.substr(header.size());
  auto error_of = [&](const std::string& content) {
    const std::string path = dir + "/f.csv";
    AtomicWriteFile(path, content);
    try {
      ReadOdometryFactorsCsv(path, map);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of(good).find("no error"), 0u);
  EXPECT_NE(error_of("a,b,qx\n" + row).find("f.csv:1: not an odometry factors file"), std::string::npos);
  EXPECT_NE(error_of(header + row.substr(0, row.rfind(',')) + "\n").find("f.csv:2: expected 47"),
            std::string::npos);
  // Row `row` with field k (0-based) replaced.
  auto with_field = [&](int k, const std::string& value) {
    std::vector<std::string> fields;
    std::stringstream in(row.substr(0, row.size() - 1));
    for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
    fields[k] = value;
    std::string out;
    for (size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
    return out + "\n";
  };
  EXPECT_NE(error_of(header + row + with_field(4, "nan")).find("f.csv:3: field 5 is not a finite number"),
            std::string::npos);
  EXPECT_NE(error_of(header + with_field(3, "25")).find("f.csv:2: b_frame 25 is no keyframe"),
            std::string::npos);
  EXPECT_NE(error_of(header + with_field(2, "1.5")).find("f.csv:2: a_frame is not a frame index"),
            std::string::npos);
  EXPECT_NE(error_of(header + with_field(7, "2")).find("f.csv:2: the rotation is not a unit quaternion"),
            std::string::npos);
  EXPECT_NE(error_of("").find("f.csv: empty"), std::string::npos);
}

}  // namespace
}  // namespace vismap::fusion
