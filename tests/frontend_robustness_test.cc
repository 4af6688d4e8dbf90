// Robustness of the tracker on real frames of the KITTI slice fed with dropped frames, a
// stretch of black frames and a pair out of order: no crash, the bad frames are reported with
// their numbers, lost frames never enter the trajectory, and tracking continues afterwards.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <sstream>

#include "datasets/dataset.h"
#include "pipeline/frontend/tracker.h"
#include "pipeline/stages/track_outputs.h"
#include "pipeline/stages/variant.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

using frontend::FrameStatus;

TEST(FrontendRobustness, DroppedBlackAndOutOfOrderFrames) {
  VISMAP_REAL_DATA(slice, "kitti/sequences/01_frames_000000-000050");
  const std::unique_ptr<StereoDataset> dataset =
      OpenDataset(std::string(VISMAP_SOURCE_DIR) + "/datasets/descriptors/kitti_01_slice.json");
  const Variant variant = LoadVariant(std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json");
  frontend::StereoRig rig{dataset->calibration().left, dataset->calibration().right,
                          dataset->calibration().right_from_left};
  frontend::Tracker tracker(rig, variant.track);

  // 0-9 normal; 10-12 dropped; 13-14; 15-17 black; 18-19; 21 before 20; 22-25.
  const std::vector<int> order = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  13, 14,
                                  15, 16, 17, 18, 19, 21, 20, 22, 23, 24, 25};
  const std::set<int> black = {15, 16, 17};
  for (int i : order) {
    frontend::StereoFrame frame;
    frame.index = dataset->frames()[i].index;
    frame.timestamp = dataset->frames()[i].timestamp;
    dataset->LoadFrame(i, &frame.image[0], &frame.image[1]);
    if (black.count(i)) {
      frame.image[0].setTo(0);
      frame.image[1].setTo(0);
    }
    for (int side = 0; side < 2; ++side)
      frame.corners[side] = features::DetectCorners(frame.image[side], variant.features.corners);
    ASSERT_NO_THROW(tracker.ProcessFrame(frame)) << "frame " << i;
  }
  std::map<int, FrameStatus> status;
  for (const frontend::FrameResult& r : tracker.results()) status[r.index] = r.status;
  ASSERT_EQ(tracker.results().size(), order.size());
  for (int i : {1, 2, 9}) EXPECT_EQ(status[i], FrameStatus::kTracked) << i;
  // Across the 0.4 s gap the motion model extrapolates by time; frame 13 is tracked.
  EXPECT_EQ(status[13], FrameStatus::kTracked);
  for (int i : black) EXPECT_EQ(status[i], FrameStatus::kLost) << i;
  // 20 arrives after 21: skipped and said so.
  EXPECT_EQ(status[20], FrameStatus::kSkipped);
  // After the black stretch the camera is found again (at most one extra frame lost).
  int tracked_after = 0;
  for (int i : {18, 19, 21, 22, 23, 24, 25}) tracked_after += status[i] == FrameStatus::kTracked;
  EXPECT_GE(tracked_after, 6);
  // Lost and skipped frames are not in the trajectory.
  const std::string tum = TumOfFrames(tracker, PoseVersion::kAnchored, false);
  const long lines = std::count(tum.begin(), tum.end(), '\n');
  long with_pose = 0;
  for (const auto& [i, s] : status) with_pose += s != FrameStatus::kLost && s != FrameStatus::kSkipped;
  EXPECT_EQ(lines, with_pose);
  EXPECT_EQ(tum.find("1.500000 "), std::string::npos);  // frame 15's time (black) is absent
}

}  // namespace
}  // namespace vismap
