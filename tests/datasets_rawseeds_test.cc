// The Rawseeds reader on small hand-made sessions: pairing, lists, selection, .csv.bz2, and
// every bad input of issue 3 giving one line that names the file (and line).
#include <bzlib.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "datasets/dataset.h"
#include "pipeline/core/errors.h"
#include "tests/test_data.h"

namespace vismap {
namespace {
namespace fs = std::filesystem;

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

void WriteBz2(const std::string& path, const std::string& text) {
  std::vector<char> out(text.size() * 2 + 1024);
  unsigned int size = static_cast<unsigned int>(out.size());
  ASSERT_EQ(BZ2_bzBuffToBuffCompress(out.data(), &size, const_cast<char*>(text.data()),
                                     static_cast<unsigned int>(text.size()), 9, 0, 0),
            BZ_OK);
  std::ofstream(path, std::ios::binary).write(out.data(), size);
}

const char kCalibration[] = R"("calibration": {
    "image_size": [32, 24],
    "fc_left": [30, 30], "cc_left": [15.5, 11.5], "kc_left": [-0.1, 0.01, 0, 0, 0],
    "fc_right": [31, 31], "cc_right": [16, 12], "kc_right": [-0.1, 0.01, 0, 0],
    "om": [0.001, 0.006, -0.005], "T": [-180.0, 0.5, 0.2], "T_unit": "mm",
    "robot_from_left": {"translation": [-0.02, 0.098, 0.745], "quaternion_xyzw": [0.5, -0.5, 0.5, -0.5]}
  })";

// A session of 6 left and 5 right frames at 15 Hz (the right's 4th is missing), with odometry
// as .csv.bz2 and a -GT-extended ground truth.
struct Session {
  std::string dir;
  std::string descriptor;
  std::vector<std::string> left_names;

  explicit Session(const std::string& name, const std::string& extra = "") {
    dir = ::vismap::testing::ScratchDir(name);
    fs::create_directories(dir + "/SVS_L");
    fs::create_directories(dir + "/SVS_R");
    cv::Mat image(24, 32, CV_8UC1, cv::Scalar(100));
    for (int i = 0; i < 6; ++i) {
      char stamp[64];
      std::snprintf(stamp, sizeof(stamp), "%d.%06d", 1235603336 + i / 15, (i * 66667) % 1000000);
      left_names.push_back(std::string("SVS_L_") + stamp + ".png");
      image.at<uint8_t>(0, 0) = static_cast<uint8_t>(i);
      cv::imwrite(dir + "/SVS_L/" + left_names.back(), image);
      // Right stamps 1 ms later (within the 5 ms default tolerance).
      std::snprintf(stamp, sizeof(stamp), "%d.%06d", 1235603336 + i / 15, (i * 66667 + 1000) % 1000000);
      if (i != 3) cv::imwrite(dir + "/SVS_R/SVS_R_" + std::string(stamp) + ".png", image);
    }
    WriteBz2(dir + "/S-ODOMETRY_XYT.csv.bz2",
             "1235603336.000000,1,0,0,0.0,0.0,0.0\n1235603336.200000,2,10,10,0.1,0.0,0.01\n"
             "1235603336.400000,3,20,20,0.2,0.001,0.02\n");
    WriteText(dir + "/S-GT-extended.csv",
              "1235603336.000000, 0.0, 0.0, 0.0\n1235603336.300000, 0.15, 0.0, 0.01\n");
    descriptor = dir + "/dataset.json";
    WriteText(
        descriptor,
        std::string("{\"name\": \"s\", \"reader\": \"rawseeds\", \"root\": \".\", \"prefix\": \"S\",\n") +
            extra + kCalibration + "}\n");
  }
};

std::string ErrorOf(const std::string& descriptor, const std::string& segment = "") {
  try {
    OpenDataset(descriptor, segment);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RawseedsReader, PairsByTimestampAndCountsUnpaired) {
  Session s("rawseeds_pairs");
  const auto dataset = OpenDataset(s.descriptor);
  ASSERT_EQ(dataset->frames().size(), 5u);
  EXPECT_EQ(dataset->report().left_images, 6);
  EXPECT_EQ(dataset->report().right_images, 5);
  EXPECT_EQ(dataset->report().unpaired_left, 1);
  EXPECT_EQ(dataset->report().unpaired_right, 0);
  EXPECT_EQ(fs::path(dataset->frames()[3].left_path).filename().string(), s.left_names[4]);
  EXPECT_NEAR(dataset->frames()[1].timestamp, 1235603336.066667, 1e-6);
  // Calibration: Bouguet T in mm -> metres; kc with 4 entries leaves k3 = 0.
  const StereoCalibration& c = dataset->calibration();
  EXPECT_NEAR(c.right_from_left.translation.x(), -0.18, 1e-12);
  EXPECT_NEAR(c.right.fx, 31.0, 0);
  EXPECT_EQ(c.right.kc[4], 0.0);
  EXPECT_NEAR(c.robot_from_left.translation.z(), 0.745, 1e-12);
  // The optical z axis points forward (robot x).
  EXPECT_NEAR((c.robot_from_left.rotation * Eigen::Vector3d::UnitZ()).x(), 1.0, 1e-12);
  // Odometry from the .csv.bz2.
  ASSERT_EQ(dataset->odometry().size(), 3u);
  EXPECT_DOUBLE_EQ(dataset->odometry()[2].x, 0.2);
  EXPECT_EQ(dataset->ground_truth_format(), "rawseeds");
  EXPECT_EQ(fs::path(dataset->ground_truth_path()).filename().string(), "S-GT-extended.csv");
  cv::Mat left, right;
  dataset->LoadFrame(3, &left, &right);
  EXPECT_EQ(left.at<uint8_t>(0, 0), 4);
  EXPECT_EQ(right.at<uint8_t>(0, 0), 4);
}

TEST(RawseedsReader, TighterToleranceLeavesNothingPaired) {
  Session s("rawseeds_tolerance", "\"pair_tolerance_s\": 0.0005,\n");
  EXPECT_NE(ErrorOf(s.descriptor).find("no left and right images pair"), std::string::npos)
      << ErrorOf(s.descriptor);
}

TEST(RawseedsReader, SegmentsSelectTimeWindowAndFrameRange) {
  Session s("rawseeds_segments",
            "\"segments\": {\"window\": {\"t_start\": 1235603336.05, \"t_end\": 1235603336.25},"
            " \"range\": {\"first_frame\": 1, \"last_frame\": 2}},\n");
  const auto window = OpenDataset(s.descriptor, "window");
  ASSERT_EQ(window->frames().size(), 2u);  // 0.0667 and 0.2; 0.1333's right partner is missing
  EXPECT_EQ(window->frames()[0].index, 0);
  const auto range = OpenDataset(s.descriptor, "range");
  ASSERT_EQ(range->frames().size(), 2u);
  EXPECT_NEAR(range->frames()[0].timestamp, 1235603336.066667, 1e-6);
  EXPECT_NE(ErrorOf(s.descriptor, "nope").find("segment 'nope'"), std::string::npos);
}

TEST(RawseedsReader, ListsFilesAreUsedWhenPresent) {
  Session s("rawseeds_lists");
  fs::create_directories(s.dir + "/S-LISTS");
  WriteText(s.dir + "/S-LISTS/S-SVS_L.lst", s.left_names[0] + "\n" + s.left_names[1] + "\n");
  const auto dataset = OpenDataset(s.descriptor);
  EXPECT_EQ(dataset->report().left_images, 2);
  EXPECT_EQ(dataset->frames().size(), 2u);
  // Unsorted list: error naming the list and its line.
  WriteText(s.dir + "/S-LISTS/S-SVS_L.lst", s.left_names[1] + "\n" + s.left_names[0] + "\n");
  EXPECT_NE(ErrorOf(s.descriptor).find("S-SVS_L.lst:2: timestamps not sorted"), std::string::npos)
      << ErrorOf(s.descriptor);
  WriteText(s.dir + "/S-LISTS/S-SVS_L.lst", s.left_names[1] + "\n" + s.left_names[1] + "\n");
  EXPECT_NE(ErrorOf(s.descriptor).find("S-SVS_L.lst:2: duplicate timestamp"), std::string::npos)
      << ErrorOf(s.descriptor);
}

TEST(RawseedsReader, BadInputNamesFileAndLine) {
  {
    Session s("rawseeds_bad_folder");
    fs::remove_all(s.dir + "/SVS_R");
    EXPECT_NE(ErrorOf(s.descriptor).find("SVS_R: camera folder missing"), std::string::npos)
        << ErrorOf(s.descriptor);
  }
  {
    Session s("rawseeds_bad_odometry");
    fs::remove(s.dir + "/S-ODOMETRY_XYT.csv.bz2");
    WriteText(s.dir + "/S-ODOMETRY_XYT.csv", "1235603336.0,1,0,0,0,0,0\n1235603336.2,2,0,0,nan,0,0\n");
    EXPECT_NE(ErrorOf(s.descriptor).find("S-ODOMETRY_XYT.csv:2: column 5 is not finite"), std::string::npos)
        << ErrorOf(s.descriptor);
    WriteText(s.dir + "/S-ODOMETRY_XYT.csv", "1235603336.2,1,0,0,0,0,0\n1235603336.0,2,0,0,0,0,0\n");
    EXPECT_NE(ErrorOf(s.descriptor).find("S-ODOMETRY_XYT.csv:2: timestamps not sorted"), std::string::npos)
        << ErrorOf(s.descriptor);
  }
  {
    Session s("rawseeds_bad_gt");
    WriteText(s.dir + "/S-GT-extended.csv", "1.0, 0, 0, 0\n1.0, 0, 0, 0\n");
    EXPECT_NE(ErrorOf(s.descriptor).find("S-GT-extended.csv:2: duplicate timestamp"), std::string::npos)
        << ErrorOf(s.descriptor);
  }
  {
    Session s("rawseeds_bad_calib");
    std::string text;
    std::getline(std::ifstream(s.descriptor), text, '\0');
    text.replace(text.find("\"kc_right\""), std::string("\"kc_right\"").size(), "\"kc_rightX\"");
    WriteText(s.descriptor, text);
    EXPECT_NE(ErrorOf(s.descriptor).find("key 'calibration.kc_right': missing"), std::string::npos)
        << ErrorOf(s.descriptor);
  }
  {
    Session s("rawseeds_unknown_key", "\"pair_tolerance\": 0.01,\n");
    EXPECT_NE(ErrorOf(s.descriptor).find("key 'pair_tolerance': unknown key"), std::string::npos)
        << ErrorOf(s.descriptor);
  }
  {
    Session s("rawseeds_bad_image");
    const auto dataset = OpenDataset(s.descriptor);
    // Truncate the left image of frame 2 to half its bytes.
    const std::string path = dataset->frames()[2].left_path;
    const std::string bytes = [&] {
      std::ifstream in(path, std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(in), {});
    }();
    WriteText(path, bytes.substr(0, bytes.size() / 2));
    cv::Mat left, right;
    try {
      dataset->LoadFrame(2, &left, &right);
      ADD_FAILURE() << "truncated image loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": unreadable or truncated image"), std::string::npos)
          << e.what();
    }
    // A right image of another size.
    cv::imwrite(dataset->frames()[1].right_path, cv::Mat(20, 32, CV_8UC1, cv::Scalar(0)));
    try {
      dataset->LoadFrame(1, &left, &right);
      ADD_FAILURE() << "size mismatch accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(dataset->frames()[1].right_path + ": size 32x20 differs"),
                std::string::npos)
          << e.what();
    }
    // One image alone (the tracker's right image at keyframes): the same checks, the same
    // message; the other image of the frame is not read.
    try {
      dataset->LoadImage(1, 1, &right);
      ADD_FAILURE() << "size mismatch accepted by LoadImage";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(dataset->frames()[1].right_path + ": size 32x20 differs"),
                std::string::npos)
          << e.what();
    }
    EXPECT_THROW(dataset->LoadImage(2, 0, &left), InputError);  // the truncated left
    dataset->LoadImage(2, 1, &right);                            // its right image is fine
    cv::Mat pair_left, pair_right;
    dataset->LoadFrame(3, &pair_left, &pair_right);
    dataset->LoadImage(3, 0, &left);
    dataset->LoadImage(3, 1, &right);
    EXPECT_EQ(cv::norm(left, pair_left, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(right, pair_right, cv::NORM_INF), 0.0);
  }
}

TEST(RawseedsReader, VerifyImagesSkipsAndCountsOnlyWhenAllowed) {
  Session strict("rawseeds_verify", "\"verify_images\": true,\n");
  Session lenient("rawseeds_verify_skip", "\"verify_images\": true, \"skip_unreadable\": true,\n");
  for (const Session* s : {&strict, &lenient}) WriteText(s->dir + "/SVS_L/" + s->left_names[2], "not a png");
  EXPECT_NE(ErrorOf(strict.descriptor).find(strict.left_names[2] + ": unreadable or truncated image"),
            std::string::npos);
  const auto dataset = OpenDataset(lenient.descriptor);
  EXPECT_EQ(dataset->frames().size(), 4u);
  EXPECT_EQ(dataset->report().skipped, 1);
}

}  // namespace
}  // namespace vismap

namespace vismap {
namespace {

// The committed Bicocca descriptor parses (calibration, segments) up to the images, which are
// not part of VISMAP_DATA: the first error must be the missing camera folder.
TEST(RawseedsReader, BicoccaDescriptorParsesUpToTheMissingImages) {
  VISMAP_REAL_DATA(root, "rawseeds/Bicocca_2009-02-25b/Bicocca_2009-02-25b-GT-extended.csv");
  setenv("VISMAP_DATA", ::vismap::testing::RealDataRoot().c_str(), 1);
  const std::string descriptor =
      std::string(VISMAP_SOURCE_DIR) + "/datasets/descriptors/bicocca_2009-02-25b.json";
  if (fs::is_directory(fs::path(root).parent_path() / "SVS_L")) GTEST_SKIP() << "images present";
  EXPECT_NE(ErrorOf(descriptor, "thesis_segment").find("SVS_L: camera folder missing"), std::string::npos)
      << ErrorOf(descriptor, "thesis_segment");
}

}  // namespace
}  // namespace vismap
