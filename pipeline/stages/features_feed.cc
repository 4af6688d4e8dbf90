#include "pipeline/stages/features_feed.h"

#include <algorithm>

#include "pipeline/core/errors.h"

namespace vismap::stages {

FeaturesFeed::FeaturesFeed(int max_ahead) : max_ahead_(std::max(1, max_ahead)) {}

bool FeaturesFeed::WaitForRoom(int i) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return detached_ || cancelled_ || i < next_take_ + max_ahead_; });
  return !detached_ && !cancelled_;
}

bool FeaturesFeed::WaitUntilBehind(const std::function<int()>& next_index) {
  const int window = std::max(1, max_ahead_ / 2);
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock,
                [&] { return detached_ || cancelled_ || failure_ || next_index() < next_take_ + window; });
  return !detached_ && !cancelled_ && !failure_;
}

bool FeaturesFeed::Wanted() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !detached_ && !cancelled_;
}

bool FeaturesFeed::cancelled() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cancelled_;
}

void FeaturesFeed::Put(int i, FeedFrame frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (detached_ || cancelled_ || i < next_take_) return;
  ready_[i] = std::move(frame);
  changed_.notify_all();
}

void FeaturesFeed::Fail(std::exception_ptr error) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!failure_) failure_ = error;
  changed_.notify_all();
}

void FeaturesFeed::Cancel() {
  std::lock_guard<std::mutex> lock(mutex_);
  cancelled_ = true;
  ready_.clear();
  changed_.notify_all();
}

FeedFrame FeaturesFeed::Take(int i) {
  std::unique_lock<std::mutex> lock(mutex_);
  VISMAP_CHECK(i == next_take_, "FeaturesFeed::Take out of order: " << i);
  changed_.wait(lock, [&] { return failure_ || ready_.count(i) > 0; });
  auto it = ready_.find(i);
  if (it == ready_.end()) std::rethrow_exception(failure_);
  FeedFrame frame = std::move(it->second);
  ready_.erase(it);
  ++next_take_;
  changed_.notify_all();
  return frame;
}

void FeaturesFeed::Detach() {
  std::lock_guard<std::mutex> lock(mutex_);
  detached_ = true;
  ready_.clear();
  changed_.notify_all();
}

}  // namespace vismap::stages
