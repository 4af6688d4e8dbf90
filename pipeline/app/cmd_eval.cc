#include "pipeline/app/commands.h"

static vismap::app::CommandRegistrar registrar("eval", [](CLI::App& app) {
  app.add_subcommand("eval", "Evaluate a trajectory against ground truth");
});
