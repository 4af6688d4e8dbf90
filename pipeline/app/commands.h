// Each subcommand lives in its own cmd_<name>.cc and registers itself with a static
// CommandRegistrar, so adding a command touches no other file:
//
//   static vismap::app::CommandRegistrar reg("eval", [](CLI::App& app) { ... });
//
// A command's callback throws InputError on bad input; main turns that into one line on
// stderr and exit code 2.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <string>

namespace vismap::app {

using RegisterFn = std::function<void(CLI::App& app)>;

// Name -> registration function, ordered by name so --help is stable.
std::map<std::string, RegisterFn>& CommandRegistry();

// The exit code main returns after a command that ran to its end (0 unless the command sets it,
// e.g. `localize`: 1 = not localized). Bad input stays exit 2, through InputError.
int& CommandExitCode();

// `text` with its newlines replaced by "; " (error messages are one line).
std::string OneLine(std::string text);

struct CommandRegistrar {
  CommandRegistrar(const std::string& name, RegisterFn fn) { CommandRegistry()[name] = std::move(fn); }
};

}  // namespace vismap::app
