// The vismap executable: one binary, CLI11 subcommands.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "pipeline/app/commands.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/version.h"

namespace vismap::app {
std::map<std::string, RegisterFn>& CommandRegistry() {
  static std::map<std::string, RegisterFn> registry;
  return registry;
}
}  // namespace vismap::app

int main(int argc, char** argv) {
  CLI::App app{"vismap: offline stereo visual SLAM reconstruction and trajectory evaluation"};
  app.set_version_flag("--version", std::string("vismap ") + vismap::ToolVersion());
  bool quiet = false, verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print only errors");
  app.add_flag("-v,--verbose", verbose, "Print details of every step");
  app.require_subcommand(1);
  app.parse_complete_callback([&] {
    vismap::SetVerbosity(quiet ? vismap::Verbosity::kQuiet
                               : verbose ? vismap::Verbosity::kVerbose : vismap::Verbosity::kNormal);
  });

  for (auto& [name, register_fn] : vismap::app::CommandRegistry()) register_fn(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const vismap::InputError& e) {
    std::fprintf(stderr, "vismap: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vismap: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
