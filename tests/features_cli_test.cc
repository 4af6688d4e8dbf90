// `vismap detect` and `vismap features` through the binary: output contract and bad input.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/features/test_images.h"
#include "tests/test_data.h"

namespace {

struct CliResult {
  int code;
  std::string out;
};

CliResult Vismap(const std::string& args) {
  const std::string out_file = vismap::testing::ScratchDir("features_cli_out") + "/stdout.txt";
  const std::string cmd = std::string(VISMAP_BINARY_DIR) + "/vismap " + args + " > " + out_file + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(out_file);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WEXITSTATUS(status), ss.str()};
}

int CountDataLines(const std::string& path, size_t* columns) {
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    size_t c = 0;
    std::string f;
    while (fields >> f) ++c;
    *columns = c;
    ++n;
  }
  return n;
}

TEST(DetectCli, WritesOneKeypointALineAndPrintsCountAndMedian) {
  const std::string dir = vismap::testing::ScratchDir("features_cli");
  ASSERT_TRUE(cv::imwrite(dir + "/tex.png", vismap::features::TexturedTestImage(320, 240, 3)));
  const CliResult surf = Vismap("detect " + dir + "/tex.png --out " + dir + "/kp.txt --repeat 3 --draw " + dir + "/kp.png");
  ASSERT_EQ(surf.code, 0) << surf.out;
  int count = -1;
  double median = -1;
  ASSERT_EQ(std::sscanf(surf.out.c_str(), "count=%d\nmedian_ms=%lf", &count, &median), 2) << surf.out;
  EXPECT_GT(count, 50);
  EXPECT_GT(median, 0.0);
  size_t columns = 0;
  EXPECT_EQ(CountDataLines(dir + "/kp.txt", &columns), count);
  EXPECT_EQ(columns, 6u + 64u);  // x y size angle response laplacian + 64 descriptor values
  EXPECT_FALSE(cv::imread(dir + "/kp.png").empty());

  const CliResult extended = Vismap("detect " + dir + "/tex.png --extended --upright --threshold 200 --out " + dir + "/e.txt");
  ASSERT_EQ(extended.code, 0) << extended.out;
  EXPECT_EQ(CountDataLines(dir + "/e.txt", &columns), std::atoi(extended.out.c_str() + 6));
  EXPECT_EQ(columns, 6u + 128u);
  for (const char* detector : {"fast", "harris", "sift"}) {
    const CliResult r = Vismap("detect " + dir + "/tex.png --detector " + std::string(detector) + " --out " + dir + "/d.txt");
    EXPECT_EQ(r.code, 0) << detector << ": " << r.out;
    EXPECT_GT(CountDataLines(dir + "/d.txt", &columns), 10) << detector;
  }
}

TEST(DetectCli, BadInputIsOneLineAndExitTwo) {
  const std::string dir = vismap::testing::ScratchDir("features_cli_bad");
  const CliResult missing = Vismap("detect " + dir + "/none.png --out " + dir + "/kp.txt");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("none.png: cannot read the image"), std::string::npos) << missing.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/kp.txt"));
  std::ofstream(dir + "/text.png") << "not an image";
  EXPECT_EQ(Vismap("detect " + dir + "/text.png --out " + dir + "/kp.txt").code, 2);
  // Tiny image: no keypoints, still a valid (header-only) file.
  ASSERT_TRUE(cv::imwrite(dir + "/tiny.png", cv::Mat(5, 5, CV_8U, cv::Scalar(7))));
  const CliResult tiny = Vismap("detect " + dir + "/tiny.png --out " + dir + "/t.txt");
  EXPECT_EQ(tiny.code, 0) << tiny.out;
  EXPECT_NE(tiny.out.find("count=0"), std::string::npos);
  const CliResult bad_dataset = Vismap("features --dataset " + dir + "/none.json --out " + dir + "/run");
  EXPECT_EQ(bad_dataset.code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir + "/run/features"));
}

}  // namespace
