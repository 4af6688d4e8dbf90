#include "pipeline/stages/keyframe_inputs_ahead.h"

#include <utility>

#include "pipeline/core/errors.h"
#include "pipeline/frontend/map_builder.h"

namespace vismap::stages {

KeyframeInputsAhead::~KeyframeInputsAhead() {
  if (worker_.joinable()) worker_.join();
}

void KeyframeInputsAhead::Start(frontend::StereoFrame frame) {
  VISMAP_CHECK(!worker_.joinable(), "KeyframeInputsAhead::Start while a frame is being prepared");
  given_ = std::move(frame);
  prepared_.reset();
  // A copy is prepared (image headers shared, the pixels only read): the given frame stays as
  // it was for the case that preparing fails.
  worker_ = std::thread([this, copy = given_]() mutable {
    try {
      frontend::PrepareKeyframeInputs(&copy, with_descriptors_, surf_scale_, 1);
      prepared_ = std::move(copy);
    } catch (...) {  // dropped: see the header
    }
  });
}

frontend::StereoFrame KeyframeInputsAhead::Finish() {
  VISMAP_CHECK(worker_.joinable(), "KeyframeInputsAhead::Finish without Start");
  worker_.join();
  frontend::StereoFrame out = prepared_ ? std::move(*prepared_) : std::move(given_);
  prepared_.reset();
  given_ = frontend::StereoFrame();
  return out;
}

}  // namespace vismap::stages
