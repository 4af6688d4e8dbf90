// Stereo matching on the real KITTI slice (rectified: true matches lie on the same row).
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/features/stereo_eval.h"
#include "tests/test_data.h"

namespace vismap::features {
namespace {

TEST(KittiStereo, MatchesLieOnTheRowAndAgreeWithSgbm) {
  VISMAP_REAL_DATA(dir, "kitti/sequences/01_frames_000000-000050");
  RectifiedStereoEvalOptions options;
  options.stereo.max_disparity = 128;
  RectifiedStereoEval sum;
  for (const char* frame : {"000000.png", "000020.png", "000040.png"}) {
    const cv::Mat left = cv::imread(dir + "/image_0/" + frame, cv::IMREAD_GRAYSCALE);
    const cv::Mat right = cv::imread(dir + "/image_1/" + frame, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(left.empty());
    ASSERT_FALSE(right.empty());
    const RectifiedStereoEval e = EvaluateRectifiedStereo(left, right, options);
    sum.unconstrained_matches += e.unconstrained_matches;
    sum.unconstrained_within_1px += e.unconstrained_within_1px;
    sum.unconstrained_outliers += e.unconstrained_outliers;
    sum.surf.matches += e.surf.matches;
    sum.surf.checked += e.surf.checked;
    sum.surf.sgbm_outliers += e.surf.sgbm_outliers;
    sum.patch.matches += e.patch.matches;
    sum.patch.checked += e.patch.checked;
    sum.patch.sgbm_outliers += e.patch.sgbm_outliers;
  }
  const double on_row = double(sum.unconstrained_within_1px) / sum.unconstrained_matches;
  const double outliers = double(sum.unconstrained_outliers) / sum.unconstrained_matches;
  const double surf_bad = double(sum.surf.sgbm_outliers) / sum.surf.checked;
  const double patch_bad = double(sum.patch.sgbm_outliers) / sum.patch.checked;
  std::printf("unconstrained %d matches, %.3f on the row, %.3f outliers; epipolar SURF %d (%.3f vs SGBM), "
              "patch %d (%.3f vs SGBM)\n",
              sum.unconstrained_matches, on_row, outliers, sum.surf.matches, surf_bad, sum.patch.matches, patch_bad);
  // Margins around the 10-frame figures of docs/features.md (78 % on the row, 9 % outliers,
  // 12 % / 19 % disagreeing with SGBM, which has its own errors).
  EXPECT_GT(sum.unconstrained_matches, 3 * 120);
  EXPECT_GT(on_row, 0.68);
  EXPECT_LT(outliers, 0.15);
  EXPECT_GT(sum.surf.matches, 3 * 150);
  EXPECT_LT(surf_bad, 0.18);
  EXPECT_GT(sum.patch.matches, 3 * 200);
  EXPECT_LT(patch_bad, 0.27);
}

}  // namespace
}  // namespace vismap::features
