#include "pipeline/stages/keyframe_inputs_ahead.h"

#include <atomic>
#include <optional>
#include <thread>
#include <utility>

#include "pipeline/core/errors.h"
#include "pipeline/frontend/map_builder.h"

namespace vismap::stages {

struct KeyframeInputsAhead::Preparation {
  std::thread worker;
  std::atomic<bool> done{false};  // set by the worker as it ends: busy() only
  // The left descriptors are made by whoever comes first: the worker after the right image's
  // part, or a keyframe that comes for the inputs before then (instead of waiting idle).
  std::atomic<bool> left_claimed{false};
  std::optional<frontend::StereoFrame> prepared;  // written by the worker, read after the join
  void Join() {
    if (worker.joinable()) worker.join();
  }
  ~Preparation() { Join(); }
};

KeyframeInputsAhead::KeyframeInputsAhead(bool with_descriptors, double surf_scale)
    : with_descriptors_(with_descriptors), surf_scale_(surf_scale), taken_(std::make_shared<int>(0)) {}

KeyframeInputsAhead::~KeyframeInputsAhead() {
  if (running_) running_->Join();
}

bool KeyframeInputsAhead::busy() const { return running_ && !running_->done.load(std::memory_order_acquire); }

void KeyframeInputsAhead::Start(int i, const frontend::StereoFrame& frame) {
  VISMAP_CHECK(!busy(), "KeyframeInputsAhead::Start while a frame is being prepared");
  if (running_) running_->Join();  // ended: the thread only exits
  auto preparation = std::make_shared<Preparation>();
  Preparation* const p = preparation.get();  // the worker holds no reference: ~Preparation joins it
  // The worker prepares a copy (image headers shared, the pixels only read), so the tracker's
  // frame is never written by another thread, and a failed preparation leaves it as it was.
  frontend::StereoFrame copy = frame;
  copy.take_keyframe_inputs = nullptr;
  const bool left = with_descriptors_ && !copy.image[0].empty();
  p->worker =
      std::thread([p, copy = std::move(copy), with = with_descriptors_, left, scale = surf_scale_]() mutable {
        try {
          frontend::PrepareRightKeyframeInputs(&copy, with, scale, 1);
          if (left && !p->left_claimed.exchange(true)) frontend::DescribeCorners(copy, 0, scale, 1);
          p->prepared = std::move(copy);
        } catch (...) {  // dropped: see the header
        }
        p->done.store(true, std::memory_order_release);
      });
  running_ = std::move(preparation);
  running_index_ = i;
  ++started_;
}

bool KeyframeInputsAhead::Attach(int i, frontend::StereoFrame* frame) const {
  if (!running_ || running_index_ != i) return false;
  frame->take_keyframe_inputs = [preparation = running_, taken = taken_, with = with_descriptors_,
                                 scale = surf_scale_](frontend::StereoFrame* copy) {
    if (with && !preparation->left_claimed.exchange(true)) {
      // Made here, while the worker makes the right image's part, or after it: then on the
      // frame's threads, the worker's core free again.
      const int threads = preparation->done.load(std::memory_order_acquire) ? copy->threads : 1;
      try {
        frontend::DescribeCorners(*copy, 0, scale, threads);
      } catch (...) {  // dropped: the keyframe meets it in its own order (the right image first)
      }
    }
    preparation->Join();
    if (!preparation->prepared) return;  // failed, or taken before
    frontend::TakePreparedKeyframeInputs(&*preparation->prepared, copy, scale);
    preparation->prepared.reset();
    ++*taken;
  };
  return true;
}

void TakeKeyframeInputs(frontend::StereoFrame* frame) {
  if (!frame->take_keyframe_inputs) return;
  const auto take = std::move(frame->take_keyframe_inputs);
  frame->take_keyframe_inputs = nullptr;
  take(frame);
}

}  // namespace vismap::stages
