// A keyframe reads its right image, right corners and corner descriptors, which the tracker makes
// only when it makes the keyframe (frame.h, map_builder.h). KeyframeInputsAhead makes them for a
// frame that is likely to become one, on a thread of its own, while the tracker works on the
// frames before it (issue 12): on the KITTI slice at 1 m a frame every frame is a keyframe; on
// bicocca and icg the motion model says when the next one is due (Tracker::KeyframeDueAt).
//
// The right image's part (image, corners, descriptors) comes first; the left descriptors are made
// by whichever comes first, the worker after that part or a keyframe that arrives before (instead
// of waiting idle). PrepareRightKeyframeInputs and DescribeCorners give the values the keyframe
// would make itself, so the bytes are the same whether or not the frame becomes one, and whenever
// the preparation ends
// (FrontendKitti.KeyframeInputsMadeAheadGiveTheOneThreadBytes,
// FrontendFast.RightCornersDetectedAtKeyframesGiveTheSameBytes). A preparation that fails is
// dropped, and the keyframe, if it is one, meets the error where it would have.
//
//   KeyframeInputsAhead ahead(with_descriptors, surf_scale);
//   ahead.Start(j, right_loaders);  // returns at once; frame j's right image part, made ahead
//   ...
//   StereoFrame frame = make_frame(j);
//   ahead.Attach(j, &frame);        // a keyframe waits for the inputs (WithRightImage); others never
//   tracker.ProcessFrame(frame);
//
// or, where the frame's tracking reads its descriptors too (a run of keyframes: the coarse pass),
// Start(j, frame) with the frame itself, Attach and TakeKeyframeInputs(&frame) before tracking it.
#pragma once

#include <memory>

#include "pipeline/frontend/frame.h"

namespace vismap::stages {

class KeyframeInputsAhead {
 public:
  KeyframeInputsAhead(bool with_descriptors, double surf_scale);
  KeyframeInputsAhead(const KeyframeInputsAhead&) = delete;
  KeyframeInputsAhead& operator=(const KeyframeInputsAhead&) = delete;
  ~KeyframeInputsAhead();  // waits for a preparation still running

  // A preparation is still running: one at a time.
  bool busy() const;
  // Starts preparing frame `i`'s keyframe inputs from a copy of `frame`: the right image's part,
  // and the left descriptors when `frame` holds the left image. `frame` may be the frame itself or
  // only its right image's loaders, made before the frame (whose left image comes from the
  // features stage in order). Its loaders must outlive this object. Not while busy().
  void Start(int i, const frontend::StereoFrame& frame);
  // Gives frame `i`, when it is the one being prepared, its take_keyframe_inputs; false otherwise.
  bool Attach(int i, frontend::StereoFrame* frame) const;
  // The frame being prepared, or prepared last (-1 before the first).
  int running_index() const { return running_index_; }

  // Frames prepared, and of those the ones whose inputs were taken (became keyframes).
  int started() const { return started_; }
  int taken() const { return *taken_; }

 private:
  struct Preparation;
  bool with_descriptors_;
  double surf_scale_;
  std::shared_ptr<Preparation> running_;  // the last one started; the frame's hook shares it
  int running_index_ = -1;
  int started_ = 0;
  std::shared_ptr<int> taken_;
};

// Waits for what is being made ahead for `frame` and moves it in; nothing when nothing is.
void TakeKeyframeInputs(frontend::StereoFrame* frame);

}  // namespace vismap::stages
