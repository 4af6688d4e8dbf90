// vismap localize: one image against a finished run's map (pipeline/stages/localize_image.h).
#include <cstdio>
#include <memory>
#include <string>

#include "pipeline/app/commands.h"
#include "pipeline/stages/localize_image.h"

namespace vismap::app {
namespace {

struct LocalizeArgs {
  std::string run, left, right, vocabulary, variant = "pipeline/variants/surf_ptam_loops.json";
};

void Register(CLI::App& app) {
  auto args = std::make_shared<LocalizeArgs>();
  CLI::App* sub = app.add_subcommand(
      "localize",
      "Localize one left image (or a stereo pair) against a finished run's map (vocabulary tree + SURF + "
      "P3P-RANSAC; exit 1 when not localized)");
  sub->footer(
      "Writes: no file; prints the keyframe matched, inliers and world_from_left (TUM order)\n"
      "on stdout, or 'not localized: REASON' (exit 1).");
  sub->add_option("--run", args->run, "Run folder with local_ba/map.bin")->required();
  sub->add_option("--left", args->left, "Left image (the map's left camera)")->required();
  sub->add_option("--right", args->right,
                  "Right image of the same stereo pair: the pose is checked against its stereo depths");
  sub->add_option("--vocabulary", args->vocabulary,
                  "Vocabulary file (default RUN/loop_candidates/vocabulary.bin, else trained on the map)");
  sub->add_option("--variant", args->variant,
                  "Variant: features and loops options (default surf_ptam_loops.json)");
  sub->callback([args] {
    LocalizeImageInputs in;
    in.run_dir = args->run;
    in.left_image = args->left;
    in.right_image = args->right;
    in.vocabulary_file = args->vocabulary;
    in.variant = LoadVariant(args->variant);
    in.options.verification = in.variant.loops.detector.verification;
    const LocalizeImageResult r = LocalizeImage(in);
    const loop::Relocalization& l = r.relocalization;
    if (!l.localized) {
      std::printf("not localized: %s\n", l.note.c_str());
      CommandExitCode() = 1;
      return;
    }
    const loop::StereoCheck& s = r.stereo;
    char stereo[200];
    std::snprintf(
        stereo, sizeof(stereo),
        "stereo check: %d of %d inliers with a stereo depth agree within %.1f px of disparity (median "
        "%.2f px)",
        s.agreeing, s.with_depth, in.stereo_check.max_disparity_error_px, s.median_disparity_error_px);
    if (!r.localized()) {
      std::printf("not localized: the right image disagrees with the pose against keyframe %lld (%s)\n",
                  static_cast<long long>(l.keyframe.value), stereo);
      CommandExitCode() = 1;
      return;
    }
    const Rigid3d& p = l.world_from_left;
    std::printf("localized against keyframe %lld (frame %d): %d inliers of %d matches, score %.4f\n",
                static_cast<long long>(l.keyframe.value), r.keyframe_frame_index, l.inliers, l.matches,
                l.score);
    if (r.stereo_checked) std::printf("%s\n", stereo);
    std::printf("world_from_left (TUM tx ty tz qx qy qz qw): %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n",
                p.translation.x(), p.translation.y(), p.translation.z(), p.rotation.x(), p.rotation.y(),
                p.rotation.z(), p.rotation.w());
  });
}

CommandRegistrar registrar("localize", Register);

}  // namespace
}  // namespace vismap::app
