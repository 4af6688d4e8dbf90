#include "pipeline/app/commands.h"
namespace vismap::app {
void RegisterEvalCommand(CLI::App& app) { app.add_subcommand("eval", "Evaluate a trajectory against ground truth"); }
}
