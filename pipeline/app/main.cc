// The vismap executable: one binary, CLI11 subcommands.
#include <CLI/CLI.hpp>
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <filesystem>

#include "pipeline/app/commands.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/log.h"
#include "pipeline/core/version.h"

namespace vismap::app {
std::map<std::string, RegisterFn>& CommandRegistry() {
  static std::map<std::string, RegisterFn> registry;
  return registry;
}
int& CommandExitCode() {
  static int code = 0;
  return code;
}
// Messages are printed as one line: newlines of wrapped library messages become "; ".
std::string OneLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at))
    text.replace(at, 1, "; ");
  return text;
}
}  // namespace vismap::app

int main(int argc, char** argv) {
  // glibc serves blocks above a dynamic threshold (128 KiB at first) by mmap and returns the
  // heap's free top above 128 KiB: every BA solve and keyframe then maps and faults its MB of
  // scratch in afresh. Kept in the heap instead (32 MiB is glibc's largest mmap threshold):
  // `vismap track` of bicocca's first 1,500 frames 15.6 -> 13.3 s wall, system time 2.2 ->
  // 0.8 s, peak RSS +3 % (docs/performance.md); the allocator never changes a result.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  CLI::App app{"vismap: offline stereo visual SLAM reconstruction and trajectory evaluation"};
  app.set_version_flag("--version", std::string("vismap ") + vismap::ToolVersion());
  bool quiet = false, verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print only errors");
  app.add_flag("-v,--verbose", verbose, "Print details of every step");
  app.require_subcommand(1);
  app.parse_complete_callback([&] {
    vismap::SetVerbosity(quiet     ? vismap::Verbosity::kQuiet
                         : verbose ? vismap::Verbosity::kVerbose
                                   : vismap::Verbosity::kNormal);
  });

  for (auto& [name, register_fn] : vismap::app::CommandRegistry()) register_fn(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print and exit 0; every other parse error is bad input: one line.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    // "A subcommand is required" also answers a misspelt command: name it.
    for (int i = 1; i < argc; ++i) {
      if (argv[i][0] == '-') continue;  // the global flags take no values
      if (vismap::app::CommandRegistry().count(argv[i])) break;
      std::string names;
      for (const auto& entry : vismap::app::CommandRegistry())
        names += (names.empty() ? "" : ", ") + entry.first;
      std::fprintf(stderr, "vismap: error: command line: unknown command '%s' (commands: %s)\n", argv[i],
                   names.c_str());
      return 2;
    }
    std::fprintf(stderr, "vismap: error: command line: %s\n", vismap::app::OneLine(e.what()).c_str());
    return 2;
  } catch (const vismap::InputError& e) {
    std::fprintf(stderr, "vismap: error: %s\n", vismap::app::OneLine(e.what()).c_str());
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // The environment, not the code: a path that cannot be created, read or replaced.
    std::fprintf(stderr, "vismap: error: %s: %s\n", e.path1().string().c_str(), e.code().message().c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vismap: internal error: %s\n", e.what());
    return 3;
  }
  return vismap::app::CommandExitCode();
}
