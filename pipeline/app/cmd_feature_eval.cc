// `vismap feature-eval --oxford DIR --out TABLE.md`: repeatability and matching score
// (pipeline/features/homography_eval.h) of SURF, U-SURF and OpenCV's SIFT on the Oxford
// affine sets (DIR/{graf,boat,bikes,leuven}/img1..6.png + H1toNp), img1 -> img2..6.
// Writes a Markdown table and, beside it, the same numbers as JSON.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/app/commands.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/config.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/output_folder.h"
#include "pipeline/features/any_detector.h"
#include "pipeline/features/homography_eval.h"
#include "pipeline/features/stereo_eval.h"

namespace {

namespace vf = vismap::features;

struct EvalArgs {
  std::string oxford;
  std::string kitti;
  int kitti_frames = 10;
  std::string out;
  std::vector<std::string> sets = {"graf", "boat", "bikes", "leuven"};
  int max_keypoints = 3000;
  std::string surf_geometry = "opencv";
  double surf_threshold = std::numeric_limits<double>::quiet_NaN();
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

// Stereo figures on a rectified KITTI-layout folder (image_0/, image_1/), summed over frames.
std::string KittiStereoTable(const EvalArgs& args, vismap::Json* json) {
  vf::RectifiedStereoEvalOptions options;
  options.stereo.max_disparity = 128;
  vf::RectifiedStereoEval sum;
  int frames = 0;
  for (int i = 0; i < args.kitti_frames; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", i * 5);
    const std::string l = args.kitti + "/image_0/" + name, r = args.kitti + "/image_1/" + name;
    if (!std::filesystem::exists(l)) break;
    const vf::RectifiedStereoEval e = vf::EvaluateRectifiedStereo(ReadGrey(l), ReadGrey(r), options);
    sum.left_keypoints += e.left_keypoints;
    sum.unconstrained_matches += e.unconstrained_matches;
    sum.unconstrained_within_1px += e.unconstrained_within_1px;
    sum.unconstrained_outliers += e.unconstrained_outliers;
    for (auto [total, part] : {std::pair{&sum.surf, &e.surf}, std::pair{&sum.patch, &e.patch}}) {
      total->matches += part->matches;
      total->checked += part->checked;
      total->sgbm_outliers += part->sgbm_outliers;
    }
    ++frames;
  }
  if (frames == 0) throw vismap::InputError(args.kitti + "/image_0/000000.png: no KITTI frames found");
  auto pct = [](int a, int b) { return b > 0 ? 100.0 * a / b : 0.0; };
  std::ostringstream md;
  char line[512];
  md << "\n| KITTI stereo (" << frames << " frames, every 5th) | matches / frame | on the row (<= 1 px) % | outliers % |\n";
  md << "|---|---|---|---|\n";
  std::snprintf(line, sizeof(line), "| SURF, unconstrained (kd-forest, ratio 0.8, mutual, Laplacian) | %.0f | %.1f | %.1f (> 2 px off the row or d < 0) |\n",
                double(sum.unconstrained_matches) / frames, pct(sum.unconstrained_within_1px, sum.unconstrained_matches),
                pct(sum.unconstrained_outliers, sum.unconstrained_matches));
  md << line;
  std::snprintf(line, sizeof(line), "| SURF, epipolar band 1.5 px | %.0f | 100 (by construction) | %.1f (vs SGBM, %d checked) |\n",
                double(sum.surf.matches) / frames, pct(sum.surf.sgbm_outliers, sum.surf.checked), sum.surf.checked);
  md << line;
  std::snprintf(line, sizeof(line), "| 8x8 patch ZMSSD on FAST, epipolar band 1.5 px | %.0f | 100 (by construction) | %.1f (vs SGBM, %d checked) |\n",
                double(sum.patch.matches) / frames, pct(sum.patch.sgbm_outliers, sum.patch.checked), sum.patch.checked);
  md << line;
  (*json)["kitti"] = {{"frames", frames},
                      {"surf_keypoints_per_frame", double(sum.left_keypoints) / frames},
                      {"unconstrained_matches", sum.unconstrained_matches},
                      {"unconstrained_within_1px", sum.unconstrained_within_1px},
                      {"unconstrained_outliers", sum.unconstrained_outliers},
                      {"surf_epipolar_matches", sum.surf.matches},
                      {"surf_epipolar_checked", sum.surf.checked},
                      {"surf_epipolar_sgbm_outliers", sum.surf.sgbm_outliers},
                      {"patch_epipolar_matches", sum.patch.matches},
                      {"patch_epipolar_checked", sum.patch.checked},
                      {"patch_epipolar_sgbm_outliers", sum.patch.sgbm_outliers}};
  return md.str();
}

void RunFeatureEval(const EvalArgs& args) {
  vismap::CheckOutputFile(args.out, {});
  vismap::CheckOutputFile(args.out + ".json", {});
  cv::setNumThreads(1);
  if (args.oxford.empty() && args.kitti.empty()) throw vismap::InputError("feature-eval: give --oxford and/or --kitti");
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
  for (int i = 0; i < 2; ++i) {
    methods[i].config.surf_geometry = args.surf_geometry;
    methods[i].config.threshold = args.surf_threshold;
  }

  std::ostringstream md;
  vismap::Json json = vismap::Json::object();
  md << "| set | method | keypoints img1 | repeatability % img1→2 … →6 | matching score % img1→2 … →6 |\n";
  md << "|---|---|---|---|---|\n";
  for (const std::string& set : args.oxford.empty() ? std::vector<std::string>() : args.sets) {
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
  if (!args.kitti.empty()) md << KittiStereoTable(args, &json);
  vismap::AtomicWriteFile(args.out, md.str());
  vismap::WriteJsonFile(args.out + ".json", json);
  std::printf("%s", md.str().c_str());
}

}  // namespace

static vismap::app::CommandRegistrar registrar("feature-eval", [](CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand(
      "feature-eval", "Repeatability and matching score of SURF, U-SURF and SIFT on the Oxford affine sets");
  sub->footer(
      "Writes: --out (the Markdown table) and --out.json (the same figures); prints the table.");
  sub->add_option("--oxford", args->oxford, "Folder holding graf/, boat/, bikes/, leuven/");
  sub->add_option("--kitti", args->kitti, "A rectified KITTI sequence folder (image_0/, image_1/): stereo figures");
  sub->add_option("--kitti-frames", args->kitti_frames, "How many frames (every 5th) to evaluate")
      ->check(CLI::Range(1, 1000));
  sub->add_option("--sets", args->sets, "Which sets (default: all four)");
  sub->add_option("--max-keypoints", args->max_keypoints, "Keep the strongest N per image (0: all)")
      ->check(CLI::Range(0, 1000000));
  sub->add_option("--surf-geometry", args->surf_geometry, "SURF filter geometry: opencv | papers")
      ->check(CLI::IsMember({"opencv", "papers"}))
      ->default_val("opencv");
  sub->add_option("--surf-threshold", args->surf_threshold,
                  "SURF Hessian threshold (default 1550; 0 with --max-keypoints N: exactly N a image)")
      ->check(CLI::Range(0.0, 1e12));
  sub->add_option("--out", args->out, "Markdown table to write (JSON beside it)")->required();
  sub->callback([args] { RunFeatureEval(*args); });
});
