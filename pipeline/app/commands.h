// Each subcommand lives in its own cmd_<name>.cc and registers itself with a static
// CommandRegistrar, so adding a command touches no other file:
//
//   static vismap::app::CommandRegistrar reg("eval", [](CLI::App& app) { ... });
//
// A command's callback throws InputError on bad input; main turns that into one line on
// stderr and exit code 2.
#pragma once

#include <functional>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

namespace vismap::app {

using RegisterFn = std::function<void(CLI::App& app)>;

// Name -> registration function, ordered by name so --help is stable.
std::map<std::string, RegisterFn>& CommandRegistry();

// `text` with its newlines replaced by "; " (error messages are one line).
std::string OneLine(std::string text);

struct CommandRegistrar {
  CommandRegistrar(const std::string& name, RegisterFn fn) { CommandRegistry()[name] = std::move(fn); }
};

}  // namespace vismap::app
