// `vismap eval` on bad input: one line naming the file and what is wrong, exit code 2, and
// no output folder left behind.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/cli_util.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

namespace fs = std::filesystem;
using testing::RunVismap;

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::ScratchDir("eval_cli");
    std::string gt;
    for (int i = 0; i < 50; ++i) gt += std::to_string(100 + i) + ", " + std::to_string(0.5 * i) + ", 0.0, 0.0\n";
    gt_ = Write("gt.csv", gt);
    std::string est;
    for (int i = 0; i < 50; ++i) est += std::to_string(100 + i) + " " + std::to_string(0.5 * i) + " 0 0 0 0 0 1\n";
    est_ = Write("est.tum", est);
  }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ + "/" + name) << text;
    return dir_ + "/" + name;
  }
  // Runs eval and checks the failure contract; returns stderr.
  std::string ExpectFailure(const std::string& args) {
    const std::string out = dir_ + "/out";
    fs::remove_all(out);
    const auto r = RunVismap("eval " + args + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("vismap: error: ", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "output written despite the error";
    for (const auto& entry : fs::directory_iterator(dir_))
      EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos);
    return r.err;
  }
  std::string dir_, gt_, est_;
};

TEST_F(EvalCli, GoodInputWritesEverything) {
  const auto r = RunVismap("-q eval --est " + est_ + " --gt " + gt_ + " --out " + dir_ + "/ok");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"metrics.json", "errors.csv", "aligned_estimate.tum", "config.json", "manifest.json"})
    EXPECT_TRUE(fs::exists(dir_ + "/ok/" + f)) << f;
  EXPECT_EQ(r.out, "");  // --quiet
}

TEST_F(EvalCli, MissingFile) {
  EXPECT_NE(ExpectFailure("--est " + dir_ + "/nope.tum --gt " + gt_).find("nope.tum: cannot open"), std::string::npos);
}

TEST_F(EvalCli, EmptyFile) {
  const std::string e = Write("empty.tum", "");
  EXPECT_NE(ExpectFailure("--est " + e + " --gt " + gt_).find("empty.tum: file holds no data rows"), std::string::npos);
}

TEST_F(EvalCli, WrongColumnCount) {
  const std::string e = Write("cols.tum", "1 2 3 4 5 6 7 8\n2 2 3 4 5 6 7\n");
  EXPECT_NE(ExpectFailure("--est " + e + " --gt " + gt_).find("cols.tum:2: expected 8 columns"), std::string::npos);
}

TEST_F(EvalCli, NanAndInf) {
  const std::string n = Write("nan.csv", "100, 0, 0, 0\n101, nan, 0, 0\n");
  EXPECT_NE(ExpectFailure("--est " + est_ + " --gt " + n).find("nan.csv:2: column 2 is not finite"), std::string::npos);
  const std::string i = Write("inf.tum", "100 0 0 0 0 0 0 1\n101 0 0 -inf 0 0 0 1\n");
  EXPECT_NE(ExpectFailure("--est " + i + " --gt " + gt_).find("inf.tum:2: column 4 is not finite"), std::string::npos);
}

TEST_F(EvalCli, NonIncreasingTimestamps) {
  const std::string g = Write("order.csv", "100, 0, 0, 0\n102, 1, 0, 0\n101, 2, 0, 0\n");
  EXPECT_NE(ExpectFailure("--est " + est_ + " --gt " + g).find("order.csv:3: timestamps must strictly increase"),
            std::string::npos);
}

TEST_F(EvalCli, NoTimeOverlap) {
  const std::string g = Write("late.csv", "500, 0, 0, 0\n501, 1, 0, 0\n502, 2, 0, 0\n503, 3, 0, 0\n");
  EXPECT_NE(ExpectFailure("--est " + est_ + " --gt " + g).find("no time overlap"), std::string::npos);
}

TEST_F(EvalCli, FewerThanThreeMatches) {
  EXPECT_NE(ExpectFailure("--est " + est_ + " --gt " + gt_ + " --t-start 110.5 --t-end 111.5")
                .find("only 1 samples match"),
            std::string::npos);
}

TEST_F(EvalCli, UnknownFormat) {
  EXPECT_NE(ExpectFailure("--est " + est_ + " --est-format csv --gt " + gt_).find("--est-format: unknown format 'csv'"),
            std::string::npos);
  EXPECT_NE(ExpectFailure("--est " + est_ + " --gt " + gt_ + " --gt-format xyz").find("--gt-format: unknown format 'xyz'"),
            std::string::npos);
}

TEST_F(EvalCli, UnknownConfigKey) {
  const std::string c = Write("cfg.json", R"({"align": "se3", "alignment": "se2"})");
  EXPECT_NE(ExpectFailure("--est " + est_ + " --gt " + gt_ + " --config " + c).find("cfg.json: key 'alignment': unknown key"),
            std::string::npos);
  const std::string t = Write("cfg2.json", R"({"plane_fit": "yes"})");
  EXPECT_NE(ExpectFailure("--est " + est_ + " --gt " + gt_ + " --config " + t).find("key 'plane_fit': expected true or false"),
            std::string::npos);
}

}  // namespace
}  // namespace vismap
