#include "pipeline/stages/vocabulary_training.h"

#include "datasets/dataset.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/features/corners.h"
#include "pipeline/features/frame_features.h"

namespace vismap {

loop::VocabularyTree TrainVocabularyOnDataset(const VocabularyTrainingInputs& in,
                                              VocabularyTrainingSummary* summary) {
  const Stopwatch watch;
  if (in.stride < 1) ThrowInputError("--stride", 0, "must be >= 1");
  const std::unique_ptr<StereoDataset> dataset = OpenDataset(in.dataset_descriptor, in.segment);
  const int frames = in.max_frames > 0
                         ? std::min<int>(in.max_frames, static_cast<int>(dataset->frames().size()))
                         : static_cast<int>(dataset->frames().size());
  const double scale =
      in.variant.features.corner_surf_scale > 0 ? in.variant.features.corner_surf_scale : 2.0;
  std::vector<loop::TrainingDocument> documents;
  VocabularyTrainingSummary s;
  Progress progress("vocab: describe", (frames + in.stride - 1) / in.stride, "images");
  for (int i = 0; i < frames; i += in.stride) {
    cv::Mat left, right;
    dataset->LoadFrame(i, &left, &right);
    const std::vector<features::Corner> corners = features::DetectCorners(left, in.variant.features.corners);
    const cv::Mat d = features::DescribeCornersWithSurf(left, corners, scale);
    progress.Tick();
    if (d.rows == 0) continue;
    loop::TrainingDocument doc;
    doc.descriptors.assign(d.ptr<float>(0), d.ptr<float>(0) + static_cast<size_t>(d.rows) * d.cols);
    documents.push_back(std::move(doc));
    s.descriptors += d.rows;
  }
  progress.Done();
  s.images = static_cast<int>(documents.size());
  if (documents.empty())
    ThrowInputError(in.dataset_descriptor, 0, "no frame gave any descriptor to train on");
  loop::VocabularyTree tree = loop::VocabularyTree::Train(documents, 64, in.variant.loops.tree);
  s.seconds = watch.Seconds();
  if (summary) *summary = s;
  return tree;
}

}  // namespace vismap
