#include "tests/fuzz/fuzz_util.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/core/artifact.h"
#include "pipeline/core/hash.h"

namespace fs = std::filesystem;

namespace vismap::fuzz {
namespace {

void RemoveScratchDir() {
  std::error_code ec;
  fs::remove_all(ScratchDir(), ec);
}

}  // namespace

const std::string& ScratchDir() {
  // Never destroyed: the exit handler that removes the folder runs after static destructors.
  static const std::string* dir = [] {
    auto* path =
        new std::string((fs::temp_directory_path() / ("vismap_fuzz." + std::to_string(::getpid()))).string());
    std::error_code ec;
    fs::remove_all(*path, ec);
    fs::create_directories(*path);
    std::atexit(RemoveScratchDir);
    return path;
  }();
  return *dir;
}

std::string WriteScratchFile(const std::string& name, const std::string& bytes) {
  const fs::path path = fs::path(ScratchDir()) / name;
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path.string();
}

void RemoveScratch(const std::string& name) {
  std::error_code ec;
  fs::remove_all(fs::path(ScratchDir()) / name, ec);
}

std::pair<std::string, std::string> SplitAtNul(const std::string& input) {
  const size_t nul = input.find('\0');
  if (nul == std::string::npos) return {input, ""};
  return {input.substr(0, nul), input.substr(nul + 1)};
}

std::string WrapInContainer(const std::string& magic, uint32_t version, const std::string& payload) {
  ByteWriter w;
  w.Put<uint32_t>(version);
  w.Put<uint64_t>(payload.size());
  Fnv1a64 h;
  h.Update(payload);
  ByteWriter tail;
  tail.Put<uint64_t>(h.Digest());
  return magic + w.bytes() + payload + tail.bytes();
}

std::string WholeFileOrWrapped(const std::string& input, const std::string& magic, uint32_t version) {
  return input.compare(0, magic.size(), magic) == 0 ? input : WrapInContainer(magic, version, input);
}

const char kRawseedsDescriptor[] = R"({
  "reader": "rawseeds", "root": "rawseeds", "prefix": "P",
  "calibration": {
    "image_size": [8, 6],
    "fc_left": [10, 10], "cc_left": [4, 3], "kc_left": [0, 0, 0, 0, 0],
    "fc_right": [10, 10], "cc_right": [4, 3], "kc_right": [0, 0, 0, 0, 0],
    "om": [0, 0, 0], "T": [-100, 0, 0], "T_unit": "mm",
    "robot_from_left": {"translation": [0, 0, 1], "quaternion_xyzw": [0.5, -0.5, 0.5, -0.5]}
  }
})";

const char kKittiDescriptor[] = R"({"reader": "kitti", "root": "kitti"})";

const char kKittiCalib[] =
    "P0: 10 0 4 0 0 10 3 0 0 0 1 0\n"
    "P1: 10 0 4 -5 0 10 3 0 0 0 1 0\n";

void MakeTinyDatasets() {
  static const bool made = [] {
    const cv::Mat image(6, 8, CV_8UC1, cv::Scalar(128));
    std::vector<uchar> png;
    cv::imencode(".png", image, png);
    const std::string bytes(png.begin(), png.end());
    for (const char* camera : {"SVS_L", "SVS_R"}) {
      for (const char* stamp : {"1.000000", "1.100000"}) {
        WriteScratchFile(std::string("rawseeds/") + camera + "/" + camera + "_" + stamp + ".png", bytes);
      }
    }
    for (const char* dir : {"image_0", "image_1"}) {
      for (const char* name : {"000000.png", "000001.png"})
        WriteScratchFile(std::string("kitti/") + dir + "/" + name, bytes);
    }
    WriteScratchFile("kitti/calib.txt", kKittiCalib);
    ::setenv("VISMAP_DATA", ScratchDir().c_str(), 1);
    return true;
  }();
  (void)made;
}

bool Verbose() {
  static const bool verbose = std::getenv("VISMAP_FUZZ_VERBOSE") != nullptr;
  return verbose;
}

int& RejectionCount() {
  static int count = 0;
  return count;
}

void ReportEscape(const char* type, const char* what) {
  std::fprintf(stderr, "fuzz: an exception other than vismap::InputError escaped the parser: %s: %s\n", type,
               what);
  std::abort();
}

}  // namespace vismap::fuzz
