// `vismap eval --config FILE` (evaluation/eval_stage.h): ReadJsonFile, EvalOptions::FromJson
// and EvalOptions::Check, as cmd_eval.cc calls them.
// fuzz-libs: vismap_evaluation
#include "evaluation/eval_stage.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vismap::fuzz::WriteScratchFile("eval.json", vismap::fuzz::AsString(data, size));
  vismap::fuzz::RunParser([&] {
    vismap::EvalOptions options;
    options.FromJson(vismap::ReadJsonFile(path), path);
    std::string error;
    options.Check(&error);
  });
  return 0;
}
