// Relocalization in the tracker (issue 9 part 5, docs/loops.md "Relocalization") end to end on
// the `tiny` synthetic preset: 30 frames blacked out in the middle, vision only (surf_ptam, no
// fusion). With relocalization the track resumes after the gap in the same gauge, with no
// re-initialization, as accurate after the gap as before it; without it (surf_ptam.json, the
// same data) the track re-initializes a new gauge at the predicted pose and the part after the
// gap is off by the distance driven in the dark.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "datasets/dataset.h"
#include "datasets/synth/synth.h"
#include "evaluation/alignment.h"
#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/stages/track_stage.h"
#include "pipeline/stages/variant.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

constexpr int kFrames = 110, kFirstBlack = 40, kEndBlack = 70;  // frames 40..69 black: 30 frames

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

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct GapRun {
  Json counts;
  int frames_after = 0;   // frames after the gap with a pose
  double ate_before = 0;  // RMS position error [m] of the frames before the gap
  double ate_after = 0;   // of the frames after it, with the alignment of the frames before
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
  out.trajectory = ReadText(in.run_dir + "/local_ba/trajectory_frames.tum");
  out.map_ply = ReadText(in.run_dir + "/local_ba/map.ply");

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
  auto rms = [&](const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& tru) {
    double sum = 0.0;
    for (size_t i = 0; i < est.size(); ++i) sum += (true_from_est * est[i] - tru[i]).squaredNorm();
    return est.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(est.size()));
  };
  out.ate_before = rms(est_before, true_before);
  out.ate_after = rms(est_after, true_after);
  std::printf("%s: %d frames after the gap, ATE before %.4f m, after %.4f m; counts %s\n", variant.c_str(),
              out.frames_after, out.ate_before, out.ate_after, out.counts.dump().c_str());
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
  // frames of the reference. Measured (seed 1): before 0.0019 m, after 0.0797 m (2.4 x the
  // reference: the pose after the gap rests on points triangulated 2.1 m back, whose stereo
  // depth error at 5 m is ~10 cm); without relocalization 1.57 m (next test). Margins: before
  // within 2 x the reference's, after within 3.5 x (a quarter of the way from the measured
  // 2.4 x to the re-initialized 47 x would be 13 x; 3.5 x leaves ~45 % over the measurement).
  EXPECT_LT(on.ate_before, 2.0 * reference.ate_before);
  EXPECT_LT(on.ate_after, 3.5 * reference.ate_after);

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
  EXPECT_GT(off.ate_after, 3.5 * reference.ate_after);  // measured 1.57 m: 47 x the reference
}

}  // namespace
}  // namespace vismap
