// The corpus replay of `make test`: built with the ordinary compiler (no libFuzzer), it feeds
// every file of the folders (or files) it is given to the harness's LLVMFuzzerTestOneInput,
// in sorted order. A harness aborts on a finding, so a reproducer that regresses fails ctest.
// A file whose name starts with "valid" must also be accepted by the parser (no InputError).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_util.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    if (fs::is_directory(arg)) {
      for (const auto& entry : fs::directory_iterator(arg))
        if (entry.is_regular_file()) files.push_back(entry.path());
    } else if (fs::is_regular_file(arg)) {
      files.push_back(arg);
    } else {
      std::fprintf(stderr, "replay: %s: no such file or folder\n", argv[i]);
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "replay: no corpus files given\n");
    return 2;
  }
  for (const fs::path& path : files) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string bytes = buffer.str();
    std::fprintf(stderr, "replay: %s (%zu bytes)\n", path.filename().c_str(), bytes.size());
    const int rejections_before = vismap::fuzz::RejectionCount();
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    if (path.filename().string().rfind("valid", 0) == 0 &&
        vismap::fuzz::RejectionCount() != rejections_before) {
      std::fprintf(stderr, "replay: %s: a valid seed was rejected (VISMAP_FUZZ_VERBOSE=1 says why)\n",
                   path.c_str());
      return 1;
    }
  }
  std::printf("replay: %zu inputs, no finding\n", files.size());
  return 0;
}
