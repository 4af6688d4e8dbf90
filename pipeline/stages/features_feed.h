// Hands frames from the features stage's workers to the track stage in the same process
// (`vismap run`, issue 12): features are a pure function of the images, so the tracker
// reading frame i from here while the workers compute i+1.. gives the bytes it would read
// from features/frames/ (tested by run_pipelined_test).
//
//   FeaturesFeed feed(8);
//   producer thread: if (!feed.WaitForRoom(i)) stop; ... feed.Put(i, std::move(item));
//   tracker thread:  FeedFrame f = feed.Take(i);    // blocks; rethrows the producer's failure
//   tracker done:    feed.Detach();                 // the producer no longer waits or keeps frames
//
// At most `max_ahead` frames past the next one taken are held (the images of a 640x480
// pair and its features are about 1 MB): the producer waits in WaitForRoom.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <map>
#include <mutex>

#include <opencv2/core.hpp>

#include "pipeline/features/frame_features.h"

namespace vismap::stages {

struct FeedFrame {
  features::FrameFeatures features;
  cv::Mat image[2];  // the decoded pair, so that the tracker does not decode it again
};

class FeaturesFeed {
 public:
  explicit FeaturesFeed(int max_ahead);
  FeaturesFeed(const FeaturesFeed&) = delete;
  FeaturesFeed& operator=(const FeaturesFeed&) = delete;

  // Producer: blocks until frame i may be computed; false when the consumer has detached or
  // cancelled (then frame i is not wanted in memory; a detached feed still returns at once).
  bool WaitForRoom(int i);
  // A helper producer: blocks while the producers are half of max_ahead or more frames ahead of
  // the consumer, i.e. until next_index() (the next frame any producer will take) < the next
  // frame taken + max_ahead / 2; false when the feed is detached, cancelled or failed.
  // next_index is read under the feed's lock each time the consumer takes a frame.
  bool WaitUntilBehind(const std::function<int()>& next_index);
  bool Wanted() const;  // false after Detach or Cancel
  void Put(int i, FeedFrame frame);
  void Fail(std::exception_ptr error);  // the producer failed: Take rethrows it
  void Cancel();                        // the consumer failed: the producer stops

  // Consumer: frame i (in order, each once); rethrows the producer's failure.
  FeedFrame Take(int i);
  void Detach();  // the consumer is done: frames are no longer kept
  bool cancelled() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::map<int, FeedFrame> ready_;
  int max_ahead_, next_take_ = 0;
  bool detached_ = false, cancelled_ = false;
  std::exception_ptr failure_;
};

}  // namespace vismap::stages
