// The KITTI sequence files (datasets/kitti_reader.cc) read through OpenDataset on a tiny
// sequence (fuzz_util.h, MakeTinyDatasets) with a fixed descriptor: the first byte picks the
// file the rest of the input becomes: 0 calib.txt, 1 times.txt, 2 poses.txt (the others are
// the valid calib.txt and no times or poses).
// fuzz-libs: vismap_datasets
#include "datasets/dataset.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = vismap::fuzz;
  static const char* kFiles[] = {"calib.txt", "times.txt", "poses.txt"};
  if (size == 0) return 0;
  fuzz::MakeTinyDatasets();
  static const std::string descriptor = fuzz::WriteScratchFile("kitti.json", fuzz::kKittiDescriptor);
  fuzz::RemoveScratch("kitti/times.txt");
  fuzz::RemoveScratch("kitti/poses.txt");
  fuzz::WriteScratchFile("kitti/calib.txt", fuzz::kKittiCalib);
  fuzz::WriteScratchFile(std::string("kitti/") + kFiles[data[0] % 3], fuzz::AsString(data + 1, size - 1));
  fuzz::RunParser([&] { vismap::OpenDataset(descriptor); });
  return 0;
}
