// `vismap dataset-info DESCRIPTOR [--segment NAME]`: what a descriptor opens to, as JSON on
// stdout (frames, time span, calibration, odometry, ground truth, pairing report).
#include <cstdio>

#include "datasets/dataset.h"
#include "datasets/descriptor.h"
#include "pipeline/app/commands.h"

namespace {

struct DatasetInfoArgs {
  std::string descriptor;
  std::string segment;
  bool load_first = false;
};

void RunDatasetInfo(const DatasetInfoArgs& args) {
  const auto dataset = vismap::OpenDataset(args.descriptor, args.segment);
  const auto& frames = dataset->frames();
  const auto& report = dataset->report();
  vismap::Json j;
  j["name"] = dataset->name();
  j["segment"] = dataset->segment();
  j["frames"] = frames.size();
  if (!frames.empty()) {
    j["t_first"] = frames.front().timestamp;
    j["t_last"] = frames.back().timestamp;
    j["first_left"] = frames.front().left_path;
  }
  j["calibration"] = vismap::datasets::WriteBouguetCalibration(dataset->calibration());
  j["baseline_m"] = dataset->calibration().right_from_left.translation.norm();
  j["odometry_samples"] = dataset->odometry().size();
  j["ground_truth"] = {{"path", dataset->ground_truth_path()},
                       {"format", dataset->ground_truth_format()},
                       {"times_path", dataset->ground_truth_times_path()},
                       {"rate_hz", dataset->ground_truth_rate_hz()}};
  j["extra_files"] = dataset->extra_files();
  j["report"] = {{"left_images", report.left_images},
                 {"right_images", report.right_images},
                 {"paired", report.paired},
                 {"unpaired_left", report.unpaired_left},
                 {"unpaired_right", report.unpaired_right},
                 {"skipped", report.skipped}};
  if (args.load_first && !frames.empty()) {
    cv::Mat left, right;
    dataset->LoadFrame(0, &left, &right);
    j["image_size"] = {left.cols, left.rows};
  }
  std::printf("%s\n", j.dump(2).c_str());
}

}  // namespace

static vismap::app::CommandRegistrar registrar("dataset-info", [](CLI::App& app) {
  auto args = std::make_shared<DatasetInfoArgs>();
  auto* sub = app.add_subcommand("dataset-info", "Open a dataset descriptor and print what it holds (JSON)");
  sub->footer(
      "Writes: no file; prints the descriptor's frames, calibration, odometry and ground truth\n"
      "as JSON on stdout.");
  sub->add_option("descriptor", args->descriptor, "Dataset descriptor JSON")->required();
  sub->add_option("--segment", args->segment,
                  "A named entry of the descriptor's \"segments\" (default: its \"segment\")");
  sub->add_flag("--load-first", args->load_first, "Also load the first stereo pair");
  sub->callback([args] { RunDatasetInfo(*args); });
});
