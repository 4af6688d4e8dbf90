// Issue 11, "Data loss and stale results" and "Errors and arguments", through the binary:
// one test per class of defect (docs/reliability.md). Every failure must be one line
// `vismap: error: ...` and exit code 2; nothing a command did not write may be deleted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>

#include "datasets/image_file.h"
#include "pipeline/core/config.h"
#include "tests/cli_util.h"
#include "tests/scoped_tmpfs.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::RunVismap;

const std::string kVariant = std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json";
constexpr int kFrames = 8;  // frames of the tiny dataset the tests render (seconds, not minutes)

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The one-line failure contract; returns stderr.
std::string ExpectOneLineError(const CommandResult& r, const std::string& what) {
  EXPECT_EQ(r.exit_code, 2) << what << "\n" << r.err;
  EXPECT_EQ(testing::CountLines(r.err), 1) << what << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("vismap: error: ", 0), 0u) << what << "\n" << r.err;
  return r.err;
}

bool Contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Every path under `dir` whose name carries a temporary tag.
std::vector<std::string> Temporaries(const std::string& dir) {
  std::vector<std::string> found;
  const std::regex tag(R"(.*\.(tmp|partial|old)\.[0-9]+$)");
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (std::regex_match(e.path().filename().string(), tag)) found.push_back(e.path().string());
  return found;
}

std::string Synth(const std::string& out, const std::string& extra = "") {
  const CommandResult r = RunVismap("-q synth --preset tiny --seed 1 --max-frames " +
                                    std::to_string(kFrames) + " --out " + out + " " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out + "/dataset.json";
}

class Reliability : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::ScratchDir("reliability"); }
  std::string dir_;
};

// --- --out never destroys what is there -------------------------------------------------

TEST_F(Reliability, EvalRefusesAnOutFolderHoldingItsInput) {
  const std::string run = dir_ + "/run/local_ba";
  fs::create_directories(run);
  std::string est, gt;
  for (int i = 0; i < 20; ++i) {
    est += std::to_string(i) + " " + std::to_string(0.1 * i) + " 0 0 0 0 0 1\n";
    gt += std::to_string(i) + ", " + std::to_string(0.1 * i) + ", 0, 0\n";
  }
  WriteText(run + "/trajectory_frames.tum", est);
  WriteText(run + "/map.ply", "ply\n");
  WriteText(dir_ + "/gt.csv", gt);
  const std::string err = ExpectOneLineError(
      RunVismap("eval --est " + run + "/trajectory_frames.tum --gt " + dir_ + "/gt.csv --out " + run),
      "input");
  EXPECT_TRUE(Contains(err, "input")) << err;
  EXPECT_TRUE(fs::exists(run + "/trajectory_frames.tum"));
  EXPECT_TRUE(fs::exists(run + "/map.ply"));
  // A foreign folder (someone's notes) and a regular file are refused too ...
  fs::create_directories(dir_ + "/notes");
  WriteText(dir_ + "/notes/thesis.tex", "x");
  WriteText(dir_ + "/file.txt", "keep");
  const std::string args = "eval --est " + run + "/trajectory_frames.tum --gt " + dir_ + "/gt.csv --out ";
  EXPECT_TRUE(Contains(ExpectOneLineError(RunVismap(args + dir_ + "/notes"), "foreign"), "did not write"));
  EXPECT_TRUE(Contains(ExpectOneLineError(RunVismap(args + dir_ + "/file.txt"), "file"), "not a folder"));
  EXPECT_EQ(testing::Slurp(dir_ + "/notes/thesis.tex"), "x");
  EXPECT_EQ(testing::Slurp(dir_ + "/file.txt"), "keep");
  // ... while vismap's own eval folder is replaced, and --overwrite replaces a foreign one.
  EXPECT_EQ(RunVismap("-q " + args + dir_ + "/eval").exit_code, 0);
  EXPECT_EQ(RunVismap("-q " + args + dir_ + "/eval").exit_code, 0);
  EXPECT_EQ(RunVismap("-q " + args + dir_ + "/notes --overwrite").exit_code, 0);
  EXPECT_FALSE(fs::exists(dir_ + "/notes/thesis.tex"));
  EXPECT_TRUE(fs::exists(dir_ + "/notes/metrics.json"));
}

TEST_F(Reliability, EveryCommandRefusesAForeignOutAndAFile) {
  const std::string data = Synth(dir_ + "/data");
  fs::create_directories(dir_ + "/foreign");
  WriteText(dir_ + "/foreign/keep.txt", "keep");
  WriteText(dir_ + "/file.txt", "keep");
  const std::vector<std::string> commands = {
      "synth --preset tiny --max-frames 2",
      "features --dataset " + data,
      "track --max-frames 3 --dataset " + data + " --variant " + kVariant,
      "run --max-frames 3 --dataset " + data + " --variant " + kVariant,
  };
  for (const std::string& command : commands) {
    for (const std::string& out : {dir_ + "/foreign", dir_ + "/file.txt"})
      ExpectOneLineError(RunVismap(command + " --out " + out), command + " --out " + out);
  }
  EXPECT_EQ(testing::Slurp(dir_ + "/foreign/keep.txt"), "keep");
  EXPECT_EQ(testing::Slurp(dir_ + "/file.txt"), "keep");
  // A dataset folder is not a run folder, nor a run folder a dataset folder.
  ExpectOneLineError(RunVismap("features --dataset " + data + " --out " + dir_ + "/data"),
                     "features into data");
  EXPECT_TRUE(fs::exists(data));
}

// --- stale cache ------------------------------------------------------------------------

TEST_F(Reliability, ReRenderedImagesInvalidateTheFeaturesAndTrackCache) {
  const std::string data = Synth(dir_ + "/data");
  const std::string run = dir_ + "/run";
  const std::string track = "-q track --dataset " + data + " --variant " + kVariant + " --out " + run;
  const std::string features = "features --config " + kVariant + " --dataset " + data + " --out " + run;
  ASSERT_EQ(RunVismap(features).exit_code, 0);
  ASSERT_EQ(RunVismap(track).exit_code, 0);
  const Json first = ReadJsonFile(run + "/local_ba/manifest.json");
  // Same images: up to date.
  EXPECT_TRUE(Contains(RunVismap(features).out, "skipped=1"));
  // `features --force` rewrites identical frames: the track key hashes content, not timings.
  ASSERT_EQ(RunVismap(features + " --force").exit_code, 0);
  EXPECT_TRUE(Contains(RunVismap(track.substr(3)).out, "up to date"));
  EXPECT_EQ(ReadJsonFile(run + "/local_ba/manifest.json")["input_hashes"], first["input_hashes"]);
  // The same dataset re-rendered with other noise into the same folder: both stages rerun.
  Synth(dir_ + "/data", "--noise 6");
  const CommandResult redone = RunVismap(features);
  EXPECT_TRUE(Contains(redone.out, "computed=" + std::to_string(kFrames))) << redone.out;
  EXPECT_FALSE(Contains(RunVismap(track.substr(3)).out, "up to date"));
  EXPECT_NE(ReadJsonFile(run + "/local_ba/manifest.json")["input_hashes"], first["input_hashes"]);
}

TEST_F(Reliability, TrackRefusesFeaturesMadeWithAnotherConfiguration) {
  const std::string data = Synth(dir_ + "/data");
  // A corner option, and the scale of the corners' SURF descriptors (what the tracker reads of
  // SURF; the blob detector's options, `surf.geometry` among them, change no byte of a features
  // folder that holds no blobs, so they are in its key only when blobs are computed).
  const std::pair<std::string, Json> changes[] = {{"/corners/fast_threshold", 30}, {"/corner_surf_scale", 2.5}};
  for (const auto& [pointer, value] : changes) {
    Json variant = ReadJsonFile(kVariant);
    variant["features"][Json::json_pointer(pointer)] = value;
    const std::string name = pointer.substr(pointer.rfind('/') + 1);
    WriteText(dir_ + "/" + name + ".json", variant.dump(2));
    const std::string run = dir_ + "/run_" + name;
    ASSERT_EQ(RunVismap("-q features --dataset " + data + " --config " + dir_ + "/" + name + ".json --out " + run)
                  .exit_code,
              0);
    const std::string err =
        ExpectOneLineError(RunVismap("track --dataset " + data + " --variant " + kVariant + " --out " + run),
                           "mismatched features");
    EXPECT_TRUE(Contains(err, name)) << err;
    EXPECT_FALSE(fs::exists(run + "/local_ba"));
  }
}

TEST_F(Reliability, MaxFramesComputesOnlyThoseFeatures) {
  const std::string data = Synth(dir_ + "/data");
  ASSERT_EQ(RunVismap("-q run --max-frames 6 --dataset " + data + " --variant " + kVariant + " --out " +
                      dir_ + "/run")
                .exit_code,
            0);
  EXPECT_EQ(ReadJsonFile(dir_ + "/run/features/manifest.json")["counts"]["frames"], 6);
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_ + "/run/features/frames")) ++files;
  EXPECT_EQ(files, 6);
}

// --- kill -9 leftovers ------------------------------------------------------------------

TEST_F(Reliability, ResumeRemovesAndNeverPromotesTemporaries) {
  const std::string data = Synth(dir_ + "/data");
  const std::string run = dir_ + "/run";
  const std::string args =
      "-q run --max-frames 6 --dataset " + data + " --variant " + kVariant + " --out " + run;
  ASSERT_EQ(RunVismap(args).exit_code, 0);
  // What a kill -9 leaves: an interrupted features.partial/ with a frame's temporary file, a
  // temporary manifest, and stage folders being staged (pid 999999999 cannot be running).
  fs::rename(run + "/features", run + "/features.partial");
  const std::string frames = run + "/features.partial/frames";
  fs::copy_file(frames + "/000001.bin", frames + "/000003.bin.tmp.999999999");
  fs::remove(frames + "/000003.bin");
  Json stamp = ReadJsonFile(run + "/features.partial/manifest.json");
  WriteText(run + "/features.partial/resume.json",
            Json{{"config_hash", stamp["config_hash"]}, {"inputs", stamp["input_hashes"]["dataset"]}}.dump());
  fs::remove(run + "/features.partial/manifest.json");
  fs::create_directories(run + "/keyframes.partial.999999999");
  fs::create_directories(run + "/local_ba.old.999999999");
  WriteText(run + "/run.json.tmp.999999999", "{");
  fs::remove_all(run + "/local_ba");
  ASSERT_EQ(RunVismap(args).exit_code, 0);
  EXPECT_EQ(Temporaries(run), std::vector<std::string>{});
  EXPECT_FALSE(fs::exists(run + "/features.partial"));
  EXPECT_TRUE(fs::exists(run + "/features/frames/000003.bin"));
}

// --- disk full --------------------------------------------------------------------------

TEST_F(Reliability, FullDiskIsOneLineAndLeavesNothing) {
  const std::string mount_point = dir_ + "/small";
  fs::create_directories(mount_point);
  const testing::ScopedTmpfs small(mount_point, "256k");
  if (!small.mounted())
    GTEST_SKIP() << "cannot mount a 256 kB tmpfs here (needs root): disk-full test skipped";
  const std::string err = ExpectOneLineError(
      RunVismap("synth --preset tiny --max-frames 20 --out " + mount_point + "/data"), "synth");
  EXPECT_TRUE(Contains(err, "No space left")) << err;
  EXPECT_TRUE(fs::is_empty(mount_point)) << "partial output left on the full disk";
  // The same for a run folder: features that do not fit.
  const std::string data = Synth(dir_ + "/data");
  // Everything the stage can store (corners alone of 8 tiny frames fit in 256 kB since issue 12).
  WriteText(dir_ + "/everything.json",
            R"({"surf_keypoints": true, "patches": true, "corner_surf_scale": 2.0, "corner_surf_cameras": "both"})");
  ExpectOneLineError(RunVismap("features --dataset " + data + " --config " + dir_ + "/everything.json --out " +
                               mount_point + "/run"),
                     "features");
  EXPECT_EQ(Temporaries(mount_point), std::vector<std::string>{});
}

// --- exit 2 and one line everywhere -----------------------------------------------------

TEST_F(Reliability, OverflowingNumbersInJsonNameFileAndLine) {
  const std::string data = Synth(dir_ + "/data");
  std::string text = testing::Slurp(data);
  text.replace(text.find("0.001"), 5, "1e999");  // pair_tolerance_s
  WriteText(dir_ + "/bad_dataset.json", text);
  fs::copy(dir_ + "/data", dir_ + "/copy", fs::copy_options::recursive);
  WriteText(dir_ + "/copy/dataset.json", text);
  std::string err =
      ExpectOneLineError(RunVismap("dataset-info " + dir_ + "/copy/dataset.json"), "descriptor");
  EXPECT_TRUE(std::regex_search(err, std::regex("dataset.json:[0-9]+: "))) << err;
  std::string variant = testing::Slurp(kVariant);
  variant.replace(variant.find("\"fast_threshold\": 15"), 20, "\"fast_threshold\": 1e999");
  WriteText(dir_ + "/variant.json", variant);
  err = ExpectOneLineError(
      RunVismap("track --dataset " + data + " --variant " + dir_ + "/variant.json --out " + dir_ + "/run"),
      "variant");
  EXPECT_TRUE(std::regex_search(err, std::regex("variant.json:[0-9]+: "))) << err;
}

// vismap starts again with glibc.malloc.hugetlb=1 (main.cc) unless VISMAP_HUGETLB=0 or the
// user's GLIBC_TUNABLES already choose; the verbose log says when the heap has it.
TEST_F(Reliability, HugePagesUnlessTurnedOff) {
  const auto log = [&](const std::string& environment) {
    const std::string err = dir_ + "/err.txt";
    std::system((environment + " " + vismap::testing::VismapBinary() + " -v dataset-info " + dir_ +
                 "/none.json 2>" + err)
                    .c_str());
    return vismap::testing::Slurp(err);
  };
  const std::string line = "memory: the heap on transparent huge pages";
  EXPECT_NE(log("env -u VISMAP_HUGETLB -u GLIBC_TUNABLES").find(line), std::string::npos);
  EXPECT_NE(log("env -u VISMAP_HUGETLB GLIBC_TUNABLES=glibc.malloc.arena_max=2").find(line),
            std::string::npos);
  EXPECT_EQ(log("env VISMAP_HUGETLB=0 -u GLIBC_TUNABLES").find(line), std::string::npos);
  EXPECT_EQ(log("env -u VISMAP_HUGETLB GLIBC_TUNABLES=glibc.malloc.hugetlb=0").find(line), std::string::npos);
  // Still the command's own one-line error after the second start.
  EXPECT_NE(log("env -u VISMAP_HUGETLB").find("none.json"), std::string::npos);
}

TEST_F(Reliability, CommandLineErrorsAreOneLineExit2) {
  const std::string data = Synth(dir_ + "/data");
  for (const std::string& args :
       {std::string("synth --preset huge --out ") + dir_ + "/x",
        "run --max-frames abc --dataset " + data + " --variant " + kVariant + " --out " + dir_ + "/r",
        std::string("frobnicate"), std::string("eval --est"), std::string("")})
    ExpectOneLineError(RunVismap(args), args);
  EXPECT_EQ(RunVismap("--help").exit_code, 0);
  EXPECT_EQ(RunVismap("--version").exit_code, 0);
  EXPECT_EQ(RunVismap("run --help").exit_code, 0);
}

TEST_F(Reliability, NonsenseValuesAreRejectedNotReplaced) {
  const std::string data = Synth(dir_ + "/data");
  const std::string run = " --dataset " + data + " --variant " + kVariant + " --out " + dir_ + "/run";
  for (const std::string& value : {"0", "-1"}) {
    ExpectOneLineError(RunVismap("run --max-frames " + value + run), "run --max-frames " + value);
    ExpectOneLineError(RunVismap("track --max-frames " + value + run), "track --max-frames " + value);
  }
  for (const std::string& option : {"--noise -1", "--noise nan", "--noise 1e999", "--odometry-noise -3",
                                    "--odometry-noise nan", "--width 0", "--height 0", "--rate 0",
                                    "--rate nan", "--laps 0", "--seed -1", "--seed x", "--max-frames -2"})
    ExpectOneLineError(RunVismap("synth --preset icg --max-frames 1 --out " + dir_ + "/s " + option),
                       "synth " + option);
  EXPECT_FALSE(fs::exists(dir_ + "/s"));
}

// --- vismap eval ------------------------------------------------------------------------

class ReliabilityEval : public Reliability {
 protected:
  std::string Est(const std::string& name, double scale, double x0 = 0.0) {
    std::string est;
    for (int i = 0; i < 30; ++i)
      est += std::to_string(i) + " " + std::to_string(x0 + scale * i) + " " +
             std::to_string(scale * (i % 5)) + " 0 0 0 0 1\n";
    WriteText(dir_ + "/" + name, est);
    return dir_ + "/" + name;
  }
  std::string Gt() {
    std::string gt;
    for (int i = 0; i < 30; ++i)
      gt +=
          std::to_string(i) + ", " + std::to_string(0.1 * i) + ", " + std::to_string(0.1 * (i % 5)) + ", 0\n";
    WriteText(dir_ + "/gt.csv", gt);
    return dir_ + "/gt.csv";
  }
  CommandResult Eval(const std::string& est, const std::string& gt, const std::string& extra = "") {
    return RunVismap("eval --est " + est + " --gt " + gt + " --out " + dir_ + "/eval " + extra);
  }
};

TEST_F(ReliabilityEval, HugeValuesAreRejectedNotNullMetrics) {
  const std::string err = ExpectOneLineError(Eval(Est("huge.tum", 1e306, 1e308), Gt()), "1e308");
  EXPECT_TRUE(Contains(err, "huge.tum:1: ")) << err;
  EXPECT_FALSE(fs::exists(dir_ + "/eval"));
}

TEST_F(ReliabilityEval, ConstantEstimateIsCalledDegenerate) {
  const std::string est = Est("still.tum", 0.0, 2.0);
  const CommandResult se2 = Eval(est, Gt());
  ASSERT_EQ(se2.exit_code, 0) << se2.err;
  EXPECT_TRUE(Contains(se2.err, "degenerate")) << se2.err;
  EXPECT_EQ(ReadJsonFile(dir_ + "/eval/metrics.json")["warnings"].size(), 1u);
  EXPECT_TRUE(Contains(ExpectOneLineError(Eval(est, Gt(), "--align sim3"), "sim3"), "still.tum"));
}

TEST_F(ReliabilityEval, CorruptFirstRowIsNotAHeader) {
  std::string est = testing::Slurp(Est("est.tum", 0.1));
  est.replace(0, 1, "0x");  // "0x 0.000000 ..." : a data row with a bad number
  WriteText(dir_ + "/est.tum", "0 0.0 0.0 zero 0 0 0 1\n" + est.substr(est.find('\n') + 1));
  const std::string err = ExpectOneLineError(Eval(dir_ + "/est.tum", Gt()), "corrupt first row");
  EXPECT_TRUE(Contains(err, "est.tum:1: ")) << err;
  // A real header is still skipped.
  WriteText(dir_ + "/headed.tum", "timestamp tx ty tz qx qy qz qw\n" + testing::Slurp(Est("plain.tum", 0.1)));
  EXPECT_EQ(Eval(dir_ + "/headed.tum", Gt()).exit_code, 0);
}

TEST_F(ReliabilityEval, OneLineGroundTruthIsNamed) {
  WriteText(dir_ + "/one.csv", "5, 0.5, 0.0, 0.0\n");
  const std::string err = ExpectOneLineError(Eval(Est("est.tum", 0.1), dir_ + "/one.csv"), "one-line gt");
  EXPECT_TRUE(Contains(err, "one.csv: ")) << err;
}

// --- images -----------------------------------------------------------------------------

TEST_F(Reliability, ImageErrorsBlameTheRightFileInOneLine) {
  fs::copy(fs::path(Synth(dir_ + "/data")).parent_path(), dir_ + "/bad", fs::copy_options::recursive);
  const std::string data = dir_ + "/bad/dataset.json";
  std::vector<std::string> lefts;
  for (const auto& e : fs::directory_iterator(dir_ + "/bad/SVS_L")) lefts.push_back(e.path().string());
  std::sort(lefts.begin(), lefts.end());
  // Frame 0: only the left image has another size (a 64x48 rendering in its place).
  const CommandResult s =
      RunVismap("-q synth --preset tiny --max-frames 1 --width 64 --height 48 --out " + dir_ + "/s");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  for (const auto& e : fs::directory_iterator(dir_ + "/s/SVS_L"))
    fs::copy_file(e.path(), lefts[0], fs::copy_options::overwrite_existing);
  std::string err =
      ExpectOneLineError(RunVismap("features --dataset " + data + " --out " + dir_ + "/run2"), "size");
  const std::string left0 = fs::path(lefts[0]).filename().string();
  EXPECT_TRUE(Contains(err, left0 + ": size 64x48")) << err;
  // A truncated PNG: one line, no libpng or OpenCV line beside it.
  const std::string bytes = testing::Slurp(lefts[1]);
  WriteText(lefts[0], bytes.substr(0, bytes.size() / 2));
  err = ExpectOneLineError(RunVismap("features --dataset " + data + " --out " + dir_ + "/run3"), "truncated");
  EXPECT_TRUE(Contains(err, left0 + ": ")) << err;
}

// The quiet PNG decoder must give OpenCV's pixels (grey and colour PNGs), or the figures move.
TEST_F(Reliability, QuietPngDecoderMatchesOpenCv) {
  std::vector<std::string> images = {fs::path(Synth(dir_ + "/data")).parent_path().string()};
  for (const auto& e : fs::directory_iterator(dir_ + "/data/SVS_L")) images[0] = e.path().string();
  cv::Mat colour(37, 53, CV_8UC3);
  cv::randu(colour, 0, 255);
  ASSERT_TRUE(cv::imwrite(dir_ + "/colour.png", colour));
  images.push_back(dir_ + "/colour.png");
  const std::string kitti =
      testing::RealDataRoot() + "/kitti/sequences/01_frames_000000-000050/image_0/000000.png";
  if (fs::exists(kitti)) images.push_back(kitti);
  for (const std::string& path : images) {
    cv::Mat expected = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (expected.channels() == 3) cv::cvtColor(expected, expected, cv::COLOR_BGR2GRAY);
    const cv::Mat got = datasets::ReadGreyImageFile(path);
    ASSERT_EQ(got.size(), expected.size()) << path;
    EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0.0) << path;
  }
}

}  // namespace
}  // namespace vismap
