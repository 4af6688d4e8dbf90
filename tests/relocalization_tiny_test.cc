// Relocalization in the tracker (issue 9 part 5, docs/loops.md "Relocalization") end to end on
// the `tiny` synthetic preset: 30 frames blacked out in the middle, vision only (surf_ptam, no
// fusion). With relocalization the track resumes after the gap in the same gauge, with no
// re-initialization, as accurate after the gap as before it; without it (surf_ptam.json, the
// same data) the track re-initializes a new gauge at the predicted pose and the part after the
// gap is off by the distance driven in the dark.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "datasets/dataset.h"
#include "datasets/synth/synth.h"
#include "evaluation/alignment.h"
#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/text_table.h"
#include "pipeline/stages/track_stage.h"
#include "pipeline/stages/variant.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

constexpr int kFrames = 110, kFirstBlack = 40, kEndBlack = 70;  // frames 40..69 black: 30 frames
constexpr int kFirstAfter = 10;        // the frames right after the gap, before the turn (frames 70..79)
constexpr double kSameAccuracy = 1.3;  // after-gap ATE / the reference's on the same frames

std::string VariantPath(const std::string& name) {
  return std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/" + name;
}

// The tiny preset's first kFrames frames, rendered once per test binary: as rendered (the
// reference) and with frames kFirstBlack..kEndBlack-1 black in both cameras.
const synth::SynthSummary& CleanTiny() {
  static const synth::SynthSummary data = [] {
    synth::SynthConfig config = synth::PresetConfig("tiny");
    config.max_frames = kFrames;
    return synth::WriteSynthDataset(config, testing::ScratchDir("tiny_clean"));
  }();
  return data;
}

const synth::SynthSummary& BlackedOutTiny() {
  static const synth::SynthSummary data = [] {
    synth::SynthConfig config = synth::PresetConfig("tiny");
    config.max_frames = kFrames;
    const synth::SynthSummary summary =
        synth::WriteSynthDataset(config, testing::ScratchDir("tiny_blacked_out"));
    const std::unique_ptr<StereoDataset> dataset = OpenDataset(summary.descriptor_path);
    const cv::Mat black =
        cv::Mat::zeros(dataset->calibration().left.height, dataset->calibration().left.width, CV_8UC1);
    for (int i = kFirstBlack; i < kEndBlack; ++i) {
      EXPECT_TRUE(cv::imwrite(dataset->frames()[i].left_path, black));
      EXPECT_TRUE(cv::imwrite(dataset->frames()[i].right_path, black));
    }
    return summary;
  }();
  return data;
}

struct GapRun {
  Json counts;
  int frames_after = 0;              // frames after the gap with a pose
  double ate_before = 0;             // RMS position error [m] of the frames before the gap
  double ate_after = 0;              // of the frames after it, with the alignment of the frames before
  double ate_first_after = 0;        // of the first kFirstAfter frames after it
  std::vector<double> errors_after;  // per frame after the gap [m]
  std::string trajectory, map_ply;
};

// Tracks the blacked-out data with `variant`; the errors of the final per-frame trajectory
// (local_ba/) against the true left-camera poses, SE(3)-aligned on the frames before the gap
// only: a new gauge after the gap shows as an error there.
GapRun TrackThroughTheGap(const std::string& variant, const std::string& run_name, bool black = true) {
  const synth::SynthSummary& data = black ? BlackedOutTiny() : CleanTiny();
  TrackStageInputs in;
  in.dataset_descriptor = data.descriptor_path;
  in.variant = LoadVariant(VariantPath(variant));
  in.run_dir = testing::ScratchDir(run_name);
  GapRun out;
  out.counts = RunTrackStage(in).counts;
  out.trajectory = ReadTextFile(in.run_dir + "/local_ba/trajectory_frames.tum");
  out.map_ply = ReadTextFile(in.run_dir + "/local_ba/map.ply");

  const std::unique_ptr<StereoDataset> dataset = OpenDataset(data.descriptor_path);
  TrajectoryReadOptions tum;
  tum.format = "tum";
  const Trajectory truth = ReadTrajectory(dataset->extra_files().at("camera_poses_tum"), tum);
  const Trajectory estimate = ReadTrajectory(in.run_dir + "/local_ba/trajectory_frames.tum", tum);
  const double gap_begin = dataset->frames()[kFirstBlack].timestamp;
  const double gap_end = dataset->frames()[kEndBlack].timestamp;
  std::vector<Eigen::Vector3d> est_before, true_before, est_after, true_after;
  for (const PoseSample& e : estimate.samples) {
    for (const PoseSample& t : truth.samples) {
      if (std::abs(t.t - e.t) > 1e-6) continue;
      if (e.t < gap_begin) est_before.push_back(e.position), true_before.push_back(t.position);
      if (e.t >= gap_end - 1e-6) est_after.push_back(e.position), true_after.push_back(t.position);
    }
  }
  out.frames_after = static_cast<int>(est_after.size());
  EXPECT_EQ(static_cast<int>(est_before.size()), kFirstBlack);
  const Sim3d true_from_est = AlignPoints(est_before, true_before, AlignmentMode::kSe3);
  auto rms = [&](const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& tru, size_t n) {
    double sum = 0.0;
    n = std::min(n, est.size());
    for (size_t i = 0; i < n; ++i) sum += (true_from_est * est[i] - tru[i]).squaredNorm();
    return n == 0 ? 0.0 : std::sqrt(sum / static_cast<double>(n));
  };
  out.ate_before = rms(est_before, true_before, est_before.size());
  out.ate_after = rms(est_after, true_after, est_after.size());
  out.ate_first_after = rms(est_after, true_after, kFirstAfter);
  std::string errors;
  for (size_t i = 0; i < est_after.size(); ++i) {
    out.errors_after.push_back((true_from_est * est_after[i] - true_after[i]).norm());
    errors += " " + std::to_string(out.errors_after.back()).substr(0, 6);
  }
  std::printf(
      "%s: %d frames after the gap, ATE before %.4f m, after %.4f m (first %d: %.4f m); counts %s\n"
      "  errors after the gap [m]:%s\n",
      variant.c_str(), out.frames_after, out.ate_before, out.ate_after, kFirstAfter, out.ate_first_after,
      out.counts.dump().c_str(), errors.c_str());
  return out;
}

// The reference: the same frames as rendered, tracked with relocalization on (never lost, so
// never asked, so the tracker runs as surf_ptam.json). Once per test binary.
const GapRun& Reference() {
  static const GapRun reference = TrackThroughTheGap("surf_ptam_relocalization.json", "reference", false);
  return reference;
}

TEST(RelocalizationTiny, ThirtyBlackFramesResumeInTheSameGauge) {
  const GapRun& reference = Reference();
  EXPECT_EQ(reference.counts["relocalization_attempts"].get<int>(), 0);
  EXPECT_EQ(reference.counts["lost_frames"].get<int>(), 0);

  const GapRun on = TrackThroughTheGap("surf_ptam_relocalization.json", "on");
  EXPECT_EQ(on.counts["reinitializations"].get<int>(), 0);  // no new gauge
  EXPECT_EQ(on.counts["relocalizations"].get<int>(), 1);    // the first frame after the gap
  EXPECT_EQ(on.counts["lost_frames"].get<int>(), kEndBlack - kFirstBlack);
  EXPECT_EQ(on.frames_after, kFrames - kEndBlack);  // every frame after the gap has a pose
  // The accuracy before the gap is the reference's; after it, with the alignment of the frames
  // before, the error grows with the distance from them even without a gap (the reference:
  // 0.0016 m before, 0.0333 m after), so the frames after the gap are compared with the same
  // frames of the reference. Measured (seed 1): before 0.0021 m (1.3 x), after 0.0400 m
  // (1.20 x the reference; 0.0797 m = 2.4 x before the relocalized keyframe's BA gated at its
  // tracking sigma and ran to convergence, tracker_relocalization.cc); without relocalization
  // 1.57 m (next test). Margins: before within 2 x the reference's; after within 1.3 x, "the
  // same accuracy": 8 % over the measured 1.20 x. Not loose: the variants of the change tried
  // (gate floor 2.0 px, the old keyframes fixed, stereo observations; docs/loops.md) measured
  // 1.10-1.33 x.
  EXPECT_LT(on.ate_before, 2.0 * reference.ate_before);
  EXPECT_LT(on.ate_after, kSameAccuracy * reference.ate_after);
  // Not the same accuracy yet: the first 10 frames after the gap (before the turn at frame 80)
  // measured 0.0563 m against the reference's 0.0121 m (4.7 x; the relocalized keyframe is
  // 6.3 cm off: it sees one wall only, docs/loops.md), 0.0781 m (6.5 x) before the change. The
  // bound, 5.5 x, is 18 % over the measurement and fails on the old 6.5 x.
  EXPECT_LT(on.ate_first_after, 5.5 * reference.ate_first_after);

  // Deterministic: the same bytes again.
  const GapRun again = TrackThroughTheGap("surf_ptam_relocalization.json", "again");
  EXPECT_EQ(again.trajectory, on.trajectory);
  EXPECT_EQ(again.map_ply, on.map_ply);
}

// The same data without relocalization: the test above fails (a new gauge at the pose the
// motion model predicted, off by the distance driven in the dark beyond its 1 s extrapolation).
TEST(RelocalizationTiny, WithoutRelocalizationTheGapStartsANewGauge) {
  const GapRun& reference = Reference();
  const GapRun off = TrackThroughTheGap("surf_ptam.json", "off");
  EXPECT_EQ(off.counts["reinitializations"].get<int>(), 1);
  EXPECT_FALSE(off.counts.contains("relocalizations"));
  EXPECT_LT(off.ate_before, 2.0 * reference.ate_before);
  EXPECT_GT(off.ate_after, kSameAccuracy * reference.ate_after);  // measured 1.57 m: 47 x the reference
}

}  // namespace
}  // namespace vismap
