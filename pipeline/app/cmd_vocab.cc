// vismap vocab train: a vocabulary tree from a dataset's frames (pipeline/stages/vocabulary_training.h).
#include <cstdio>
#include <memory>

#include "pipeline/app/commands.h"
#include "pipeline/stages/vocabulary_training.h"

namespace vismap::app {
namespace {

struct VocabArgs {
  std::string dataset, segment, variant = "pipeline/variants/surf_ptam_loops.json", out;
  int stride = 10;
  int max_frames = 0;
};

void Register(CLI::App& app) {
  auto args = std::make_shared<VocabArgs>();
  CLI::App* vocab = app.add_subcommand("vocab", "Vocabulary trees for loop detection");
  vocab->footer("Writes: see vismap vocab train --help (the vocabulary file given by --out).");
  vocab->require_subcommand(1);
  CLI::App* sub = vocab->add_subcommand("train", "Train a vocabulary tree on a dataset's frames");
  sub->footer(
      "Writes: --out, the vocabulary tree (binary), for vismap loops --vocabulary and vismap localize\n"
      "--vocabulary. Prints its word, image and descriptor counts.");
  sub->add_option("--dataset", args->dataset, "Dataset descriptor JSON")->required();
  sub->add_option("--segment", args->segment, "Named segment of the descriptor");
  sub->add_option(
      "--variant", args->variant,
      "Variant: its features.corners / corner_surf_scale describe the frames, loops.vocabulary.tree "
      "shapes the tree (default pipeline/variants/surf_ptam_loops.json)");
  sub->add_option("--stride", args->stride, "Use every N-th frame (default 10)");
  sub->add_option("--max-frames", args->max_frames, "Only the first N frames");
  sub->add_option("--out", args->out, "Vocabulary file to write")->required();
  sub->callback([args] {
    VocabularyTrainingInputs in;
    in.dataset_descriptor = args->dataset;
    in.segment = args->segment;
    in.variant = LoadVariant(args->variant);
    in.stride = args->stride;
    in.max_frames = args->max_frames;
    VocabularyTrainingSummary s;
    const loop::VocabularyTree tree = TrainVocabularyOnDataset(in, &s);
    tree.Save(args->out);
    std::printf("wrote %s: %d words from %d images, %lld descriptors, %.1f s\n", args->out.c_str(),
                tree.num_words(), s.images, static_cast<long long>(s.descriptors), s.seconds);
  });
}

CommandRegistrar registrar("vocab", Register);

}  // namespace
}  // namespace vismap::app
