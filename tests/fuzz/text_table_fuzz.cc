// ReadTextTable (pipeline/core/text_table.h): the first byte picks the options (bit 0: a
// ".bz2" file, bits 1-2: accepted columns any / {1} / {4, 13} / {7}, bit 3: no header
// allowed, bit 4: non-finite values allowed); the rest is the file.
// fuzz-libs: vismap_core
#include <vector>

#include "pipeline/core/text_table.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  if (size == 0) return 0;
  const uint8_t mode = data[0];
  vismap::TextTableOptions options;
  static const std::vector<int> kColumns[] = {{}, {1}, {4, 13}, {7}};
  options.columns = kColumns[(mode >> 1) & 3];
  options.allow_header = (mode & 8) == 0;
  options.require_finite = (mode & 16) == 0;
  const std::string path =
      fuzz::WriteScratchFile((mode & 1) ? "table.csv.bz2" : "table.csv", fuzz::AsString(data + 1, size - 1));
  fuzz::RunParser([&] { vismap::ReadTextTable(path, options); });
  return 0;
}
