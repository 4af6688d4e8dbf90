// `vismap feature-eval --oxford DIR --out TABLE.md`: repeatability and matching score
// (pipeline/features/homography_eval.h) of SURF, U-SURF and OpenCV's SIFT on the Oxford
// affine sets (DIR/{graf,boat,bikes,leuven}/img1..6.png + H1toNp), img1 -> img2..6.
// Writes a Markdown table and, beside it, the same numbers as JSON.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/app/commands.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/config.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/features/any_detector.h"
#include "pipeline/features/homography_eval.h"

namespace {

namespace vf = vismap::features;

struct EvalArgs {
  std::string oxford;
  std::string out;
  std::vector<std::string> sets = {"graf", "boat", "bikes", "leuven"};
  int max_keypoints = 3000;
};

cv::Mat ReadGrey(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw vismap::InputError(path + ": cannot read the image");
  return m;
}

Eigen::Matrix3d ReadHomography(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw vismap::InputError(path + ": cannot open the homography");
  Eigen::Matrix3d h;
  for (int i = 0; i < 9; ++i)
    if (!(in >> h(i / 3, i % 3))) throw vismap::InputError(path + ": expected 9 numbers (3x3, row-major)");
  return h;
}

void RunFeatureEval(const EvalArgs& args) {
  cv::setNumThreads(1);
  struct Method {
    std::string name;
    vf::AnyDetectorConfig config;
  };
  std::vector<Method> methods(3);
  methods[0].name = "SURF";
  methods[1].name = "U-SURF";
  methods[1].config.upright = true;
  methods[2].name = "SIFT (OpenCV)";
  methods[2].config.detector = "sift";
  for (Method& m : methods) m.config.max_keypoints = args.max_keypoints;

  std::ostringstream md;
  vismap::Json json = vismap::Json::object();
  md << "| set | method | keypoints img1 | repeatability % img1→2 … →6 | matching score % img1→2 … →6 |\n";
  md << "|---|---|---|---|---|\n";
  for (const std::string& set : args.sets) {
    const std::string dir = args.oxford + "/" + set;
    std::vector<cv::Mat> images;
    for (int i = 1; i <= 6; ++i) images.push_back(ReadGrey(dir + "/img" + std::to_string(i) + ".png"));
    std::vector<Eigen::Matrix3d> h(7);
    for (int i = 2; i <= 6; ++i) h[i] = ReadHomography(dir + "/H1to" + std::to_string(i) + "p");
    for (const Method& m : methods) {
      std::vector<vf::GenericFeatures> features;
      for (const cv::Mat& image : images) features.push_back(vf::DetectAndDescribeAny(image, m.config));
      std::ostringstream rep, score;
      vismap::Json rows = vismap::Json::array();
      for (int i = 2; i <= 6; ++i) {
        const vf::HomographyEvalResult r =
            vf::EvaluateHomographyPair(features[0], images[0].size(), features[i - 1], images[i - 1].size(), h[i]);
        char buffer[32];
        std::snprintf(buffer, sizeof(buffer), "%s%.1f", i > 2 ? " / " : "", 100 * r.repeatability);
        rep << buffer;
        std::snprintf(buffer, sizeof(buffer), "%s%.1f", i > 2 ? " / " : "", 100 * r.matching_score);
        score << buffer;
        rows.push_back({{"pair", "1-" + std::to_string(i)}, {"n1", r.n1}, {"n2", r.n2},
                        {"correspondences", r.correspondences}, {"repeatability", r.repeatability},
                        {"matches", r.matches}, {"correct_matches", r.correct_matches},
                        {"matching_score", r.matching_score}});
      }
      md << "| " << set << " | " << m.name << " | " << features[0].keypoints.size() << " | " << rep.str() << " | "
         << score.str() << " |\n";
      json[set][m.name] = rows;
      vismap::LogInfo(set + " " + m.name + ": repeatability " + rep.str() + "; matching score " + score.str());
    }
  }
  vismap::AtomicWriteFile(args.out, md.str());
  vismap::WriteJsonFile(args.out + ".json", json);
  std::printf("%s", md.str().c_str());
}

}  // namespace

static vismap::app::CommandRegistrar registrar("feature-eval", [](CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand(
      "feature-eval", "Repeatability and matching score of SURF, U-SURF and SIFT on the Oxford affine sets");
  sub->add_option("--oxford", args->oxford, "Folder holding graf/, boat/, bikes/, leuven/")->required();
  sub->add_option("--sets", args->sets, "Which sets (default: all four)");
  sub->add_option("--max-keypoints", args->max_keypoints, "Keep the strongest N per image (0: all)")
      ->check(CLI::Range(0, 1000000));
  sub->add_option("--out", args->out, "Markdown table to write (JSON beside it)")->required();
  sub->callback([args] { RunFeatureEval(*args); });
});
