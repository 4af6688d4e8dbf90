// `vismap detect IMAGE --detector {surf,harris,fast,sift} ... --out FILE`: the tool for looking
// at features. Writes one keypoint a line (x y size angle response laplacian, then the
// descriptor values), prints count=N and, with --repeat N, median_ms=X (detect + describe,
// one thread, image loading excluded); --draw PNG draws them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/app/commands.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/output_folder.h"
#include "pipeline/features/any_detector.h"

namespace {

struct DetectArgs {
  std::string image;
  std::string out;
  std::string draw;
  vismap::features::AnyDetectorConfig config;
  int repeat = 0;
};

std::string FormatFeatures(const vismap::features::GenericFeatures& f) {
  std::ostringstream os;
  os << "# x y size angle response laplacian descriptor[" << f.descriptors.cols << "]\n";
  char buffer[64];
  for (size_t i = 0; i < f.keypoints.size(); ++i) {
    const auto& k = f.keypoints[i];
    std::snprintf(buffer, sizeof(buffer), "%.3f %.3f %.3f %.3f %.6g %d", k.x, k.y, k.size, k.angle, k.response,
                  k.laplacian);
    os << buffer;
    const float* d = f.descriptors.ptr<float>(static_cast<int>(i));
    for (int c = 0; c < f.descriptors.cols; ++c) {
      std::snprintf(buffer, sizeof(buffer), " %.6g", d[c]);
      os << buffer;
    }
    os << '\n';
  }
  return os.str();
}

void Draw(const cv::Mat& grey, const vismap::features::GenericFeatures& f, const std::string& path) {
  cv::Mat canvas;
  cv::cvtColor(grey, canvas, cv::COLOR_GRAY2BGR);
  for (const auto& k : f.keypoints) {
    const cv::Point2f c(k.x, k.y);
    const float radius = std::max(2.f, k.size / 2.f);
    const cv::Scalar colour = k.laplacian < 0 ? cv::Scalar(255, 128, 0) : cv::Scalar(0, 200, 255);
    cv::circle(canvas, c, cvRound(radius), colour, 1, cv::LINE_AA);
    const double a = k.angle * CV_PI / 180.0;
    cv::line(canvas, c, c + cv::Point2f(radius * std::cos(a), radius * std::sin(a)), colour, 1, cv::LINE_AA);
  }
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", canvas, png)) throw vismap::InputError(path + ": cannot encode the drawing as PNG");
  vismap::AtomicWriteFile(path, std::string(png.begin(), png.end()));
}

void RunDetect(const DetectArgs& args) {
  vismap::CheckOutputFile(args.out, {args.image, args.draw});
  if (!args.draw.empty()) vismap::CheckOutputFile(args.draw, {args.image, args.out});
  const cv::Mat grey = cv::imread(args.image, cv::IMREAD_GRAYSCALE);
  if (grey.empty()) throw vismap::InputError(args.image + ": cannot read the image (missing or not an image)");
  cv::setNumThreads(1);  // timings and results are single-threaded
  vismap::features::GenericFeatures features = vismap::features::DetectAndDescribeAny(grey, args.config);
  if (args.repeat > 0) {
    std::vector<double> ms;
    for (int i = 0; i < args.repeat; ++i) {
      vismap::Stopwatch watch;
      features = vismap::features::DetectAndDescribeAny(grey, args.config);
      ms.push_back(watch.Seconds() * 1e3);
    }
    std::sort(ms.begin(), ms.end());
    const double median = ms.size() % 2 ? ms[ms.size() / 2] : 0.5 * (ms[ms.size() / 2 - 1] + ms[ms.size() / 2]);
    std::printf("count=%zu\nmedian_ms=%.2f\n", features.keypoints.size(), median);
  } else {
    std::printf("count=%zu\n", features.keypoints.size());
  }
  vismap::AtomicWriteFile(args.out, FormatFeatures(features));
  if (!args.draw.empty()) Draw(grey, features, args.draw);
}

}  // namespace

static vismap::app::CommandRegistrar registrar("detect", [](CLI::App& app) {
  auto args = std::make_shared<DetectArgs>();
  CLI::App* sub = app.add_subcommand("detect", "Detect and describe features in one image (one keypoint a line)");
  sub->footer(
      "Writes: --out, a text file: a '# x y size angle response laplacian descriptor[D]' header,\n"
      "then one keypoint a line; with --draw also that PNG. Prints count=N (and median_ms=X with --repeat).");
  sub->add_option("image", args->image, "Input image (converted to greyscale)")->required();
  sub->add_option("--detector", args->config.detector, "surf | harris | fast | sift")
      ->check(CLI::IsMember({"surf", "harris", "fast", "sift"}))
      ->default_val("surf");
  sub->add_option("--threshold", args->config.threshold,
                  "SURF Hessian threshold (1550; OpenCV's scale), FAST threshold (20), Harris quality (0.01), SIFT contrast (0.04)");
  sub->add_option("--octaves", args->config.octaves, "SURF octaves (4) / corner pyramid levels (4)")
      ->check(CLI::Range(1, 8));
  sub->add_option("--layers", args->config.layers, "SURF layers per octave (2) / SIFT layers (3)")
      ->check(CLI::Range(1, 8));
  sub->add_flag("--upright", args->config.upright, "U-SURF: no orientation");
  sub->add_flag("--extended", args->config.extended, "128-d SURF descriptor");
  sub->add_option("--geometry", args->config.surf_geometry,
                  "SURF filter geometry: opencv (OpenCV's counts and thresholds) | papers")
      ->check(CLI::IsMember({"opencv", "papers"}))
      ->default_val("opencv");
  sub->add_option("--repeat", args->repeat, "Time detect + describe over N runs and print median_ms")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--out", args->out, "Output text file, one keypoint a line")->required();
  sub->add_option("--draw", args->draw, "Also draw the keypoints into this PNG");
  sub->callback([args] { RunDetect(*args); });
});
