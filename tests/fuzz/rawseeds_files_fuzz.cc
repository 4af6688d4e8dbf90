// The Rawseeds session files (datasets/rawseeds_reader.cc, RAWSEEDS.md) read through
// OpenDataset on a tiny session (fuzz_util.h, MakeTinyDatasets) with a fixed descriptor: the
// first byte picks the file the rest of the input becomes (the others are absent):
//   0 P-ODOMETRY_XYT.csv   1 P-ODOMETRY_XYT.csv.bz2   2 P-GT-extended.csv
//   3 P-GROUNDTRUTH.csv    4 P-LISTS/P-SVS_L.lst      5 P-LISTS/P-SVS_L.csv
// fuzz-libs: vismap_datasets
#include "datasets/dataset.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  static const char* kFiles[] = {"P-ODOMETRY_XYT.csv", "P-ODOMETRY_XYT.csv.bz2", "P-GT-extended.csv",
                                 "P-GROUNDTRUTH.csv",  "P-LISTS/P-SVS_L.lst",    "P-LISTS/P-SVS_L.csv"};
  if (size == 0) return 0;
  fuzz::MakeTinyDatasets();
  static const std::string descriptor = fuzz::WriteScratchFile("rawseeds.json", fuzz::kRawseedsDescriptor);
  for (const char* f : kFiles) fuzz::RemoveScratch(std::string("rawseeds/") + f);
  fuzz::RemoveScratch("rawseeds/P-LISTS");
  fuzz::WriteScratchFile(std::string("rawseeds/") + kFiles[data[0] % 6], fuzz::AsString(data + 1, size - 1));
  fuzz::RunParser([&] { vismap::OpenDataset(descriptor); });
  return 0;
}
