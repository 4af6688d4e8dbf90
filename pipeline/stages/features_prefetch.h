// The track stage on cached features (`vismap track`, or `vismap run` when the features stage
// is up to date: how a study re-runs tracking) reads each frame's features from features/frames/
// and decodes its left image. FeaturesPrefetch does both on a thread of its own, up to
// `max_ahead` frames ahead of the tracker, through a FeaturesFeed (features_feed.h): the same
// reads in the same order, so the same bytes; a failed read reaches the tracker when it takes
// that frame, as the read in its own loop would.
//
//   FeaturesPrefetch prefetch(dataset, run_dir + "/features", n, variant.features);
//   for (i...) FeedFrame f = prefetch.feed().Take(i);
//   prefetch.Finish();  // or the destructor: cancels the reader and joins it
#pragma once

#include <string>
#include <thread>

#include "datasets/dataset.h"
#include "pipeline/features/frame_features.h"
#include "pipeline/stages/features_feed.h"

namespace vismap::stages {

class FeaturesPrefetch {
 public:
  // `dataset` must outlive this; LoadImage is called from the reader thread. With `features`
  // keeping the corner descriptors in memory only (corner_descriptors "memory"), the reader
  // also makes the left image's descriptors again, as the features stage made them.
  FeaturesPrefetch(const StereoDataset& dataset, std::string features_dir, int frames,
                   const features::FeatureOptions& features, int max_ahead = 8);
  FeaturesPrefetch(const FeaturesPrefetch&) = delete;
  FeaturesPrefetch& operator=(const FeaturesPrefetch&) = delete;
  ~FeaturesPrefetch();

  FeaturesFeed& feed() { return feed_; }
  // The tracker is done: the reader stops and is joined.
  void Finish();

 private:
  FeaturesFeed feed_;
  std::thread reader_;
};

}  // namespace vismap::stages
