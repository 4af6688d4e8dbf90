// OpenDataset (datasets/dataset.h): the input is a dataset descriptor JSON, opened beside a
// tiny Rawseeds session ("rawseeds") and KITTI sequence ("kitti"), with VISMAP_DATA set to
// their folder (fuzz_util.h, MakeTinyDatasets), so that both readers and the calibration,
// segment and path handling behind them are reached.
// fuzz-libs: vismap_datasets
#include "datasets/dataset.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  fuzz::MakeTinyDatasets();
  const std::string path = fuzz::WriteScratchFile("descriptor.json", fuzz::AsString(data, size));
  fuzz::RunParser([&] { vismap::OpenDataset(path); });
  return 0;
}
