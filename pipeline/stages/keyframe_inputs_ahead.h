// A keyframe reads its right image, right corners and corner descriptors, which the tracker makes
// only when it makes the keyframe (frame.h, map_builder.h). Where keyframes come in runs (the KITTI
// slice at 1 m a frame: every frame), KeyframeInputsAhead makes the next frame's on a thread of its
// own while the tracker works on the current one (issue 12). PrepareKeyframeInputs gives the values
// the keyframe would make itself, so the bytes are the same whether or not the frame becomes one
// (FrontendKitti.KeyframeInputsMadeAheadGiveTheOneThreadBytes); a preparation that fails is
// dropped, and the keyframe, if it is one, meets the error where it would have.
//
//   KeyframeInputsAhead ahead(with_descriptors, surf_scale);
//   ahead.Start(std::move(next));       // the frame after the one about to be tracked
//   tracker.ProcessFrame(current);
//   StereoFrame next = ahead.Finish();  // joined: prepared, or as given
#pragma once

#include <optional>
#include <thread>

#include "pipeline/frontend/frame.h"

namespace vismap::stages {

class KeyframeInputsAhead {
 public:
  KeyframeInputsAhead(bool with_descriptors, double surf_scale)
      : with_descriptors_(with_descriptors), surf_scale_(surf_scale) {}
  KeyframeInputsAhead(const KeyframeInputsAhead&) = delete;
  KeyframeInputsAhead& operator=(const KeyframeInputsAhead&) = delete;
  ~KeyframeInputsAhead();  // joins a preparation still running

  // Starts preparing `frame` (its loaders must outlive Finish); one frame at a time.
  void Start(frontend::StereoFrame frame);
  bool started() const { return worker_.joinable(); }
  // Waits for the preparation: the prepared frame, or the frame as given when it failed.
  frontend::StereoFrame Finish();

 private:
  bool with_descriptors_;
  double surf_scale_;
  frontend::StereoFrame given_;
  std::optional<frontend::StereoFrame> prepared_;  // written by worker_ only, read after the join
  std::thread worker_;
};

}  // namespace vismap::stages
