// Each subcommand lives in its own cmd_<name>.cc and registers itself on the CLI11 app.
// To add one: write cmd_<name>.cc with a Register<Name>Command, declare it here, and call it
// in main.cc. A command's callback throws InputError on bad input; main turns that into one
// line on stderr and exit code 2.
#pragma once

#include <CLI/CLI.hpp>

namespace vismap::app {

void RegisterEvalCommand(CLI::App& app);

}  // namespace vismap::app
