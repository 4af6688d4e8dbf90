#include "pipeline/stages/features_prefetch.h"

#include <exception>
#include <utility>

#include "pipeline/stages/features_stage.h"

namespace vismap::stages {

FeaturesPrefetch::FeaturesPrefetch(const StereoDataset& dataset, std::string features_dir, int frames,
                                   const features::FeatureOptions& features, int max_ahead)
    : feed_(max_ahead) {
  const bool describe = features.CornerDescriptorsInMemoryOnly();
  reader_ =
      std::thread([this, &dataset, dir = std::move(features_dir), frames, describe, options = features] {
        try {
          for (int i = 0; i < frames && feed_.WaitForRoom(i); ++i) {
            FeedFrame item;
            // The left image only, as the loop read it: the right one when a keyframe needs it.
            dataset.LoadImage(i, 0, &item.image[0]);
            item.features = ReadFeaturesFrame(dir, i);
            features::CameraFeatures& left = item.features.left;
            if (describe && left.corner_descriptors.empty())
              left.corner_descriptors =
                  features::DescribeCornersAsOptions(item.image[0], left.corners, options);
            feed_.Put(i, std::move(item));
          }
        } catch (...) {
          feed_.Fail(std::current_exception());
        }
      });
}

void FeaturesPrefetch::Finish() {
  if (!reader_.joinable()) return;
  feed_.Detach();
  reader_.join();
}

FeaturesPrefetch::~FeaturesPrefetch() {
  if (!reader_.joinable()) return;
  feed_.Cancel();  // the tracker failed: the reader stops waiting for room
  reader_.join();
}

}  // namespace vismap::stages
