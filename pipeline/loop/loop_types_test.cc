#include "pipeline/loop/loop_types.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pipeline/core/errors.h"

namespace vismap::loop {
namespace {

std::string TempPath(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/loop_types_test";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

TEST(LoopsFile, RoundTripKeepsEveryField) {
  AcceptedLoop loop;
  loop.query = frontend::KeyframeId(41);
  loop.match = frontend::KeyframeId(3);
  loop.score = 0.375;
  loop.surf_matches = 120;
  loop.inliers = 87;
  loop.match_from_query = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0, 1, 0))),
                                  Eigen::Vector3d(0.1, -0.2, 0.05));
  loop.inlier_matches = {{7, frontend::MapPointId(1001)}, {9, frontend::MapPointId(17)}};
  const std::string path = TempPath("loops.json");
  WriteLoopsFile(path, {loop, loop});
  const std::vector<AcceptedLoop> read = ReadLoopsFile(path);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].query, loop.query);
  EXPECT_EQ(read[0].match, loop.match);
  EXPECT_EQ(read[0].score, loop.score);
  EXPECT_EQ(read[0].surf_matches, 120);
  EXPECT_EQ(read[0].inliers, 87);
  EXPECT_LT((read[0].match_from_query.translation - loop.match_from_query.translation).norm(), 1e-15);
  EXPECT_LT(read[0].match_from_query.rotation.angularDistance(loop.match_from_query.rotation), 1e-12);
  ASSERT_EQ(read[0].inlier_matches.size(), 2u);
  EXPECT_EQ(read[0].inlier_matches[1].first, 9);
  EXPECT_EQ(read[0].inlier_matches[1].second, frontend::MapPointId(17));
}

TEST(LoopsFile, MalformedEntriesNameFileAndLoop) {
  const std::string path = TempPath("bad_loops.json");
  std::ofstream(path) << R"({"format_version": 1, "loops": [{"query": 4, "match": 1}]})";
  try {
    ReadLoopsFile(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("loops[0]"), std::string::npos) << e.what();
  }
  std::ofstream(path) << R"({"format_version": 2, "loops": []})";
  EXPECT_THROW(ReadLoopsFile(path), InputError);
  EXPECT_THROW(ReadLoopsFile(TempPath("missing.json")), InputError);
}

}  // namespace
}  // namespace vismap::loop
