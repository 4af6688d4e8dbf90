// The vismap executable: one binary, CLI11 subcommands.
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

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

// Transparent huge pages for the heap and large blocks: glibc's glibc.malloc.hugetlb=1 madvises
// them MADV_HUGEPAGE, which is what the kernel's THP mode "madvise" (Debian's default) waits
// for. On this VM page faults were a fifth of `vismap ba`: 9.25 -> 7.1-7.4 s, bicocca's whole
// path with every stage 68.8 / 69.1 -> 67.3 / 67.0 s, peak RSS +1 %, the same bytes
// (docs/performance.md). glibc reads its tunables at startup only, so the first start executes
// itself again with the tunable added; VISMAP_HUGETLB=0 leaves it off (set it under valgrind or a
// debugger, which would see the exec). A failed exec goes on.
void StartAgainWithHugePages(char** argv) {
  if (std::getenv("VISMAP_HUGETLB") != nullptr) return;  // set: off, or this is the second start
  const char* given = std::getenv("GLIBC_TUNABLES");
  std::string tunables = given != nullptr ? given : "";
  if (tunables.find("glibc.malloc.hugetlb") != std::string::npos) return;  // the user's choice
  tunables += (tunables.empty() ? "" : ":") + std::string("glibc.malloc.hugetlb=1");
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0 || setenv("VISMAP_HUGETLB", "1", 1) != 0) return;
  execv("/proc/self/exe", argv);
}
}  // namespace vismap::app

int main(int argc, char** argv) {
  vismap::app::StartAgainWithHugePages(argv);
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
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables != nullptr && std::string(tunables).find("glibc.malloc.hugetlb=1") != std::string::npos)
      vismap::LogVerbose(
          "memory: the heap on transparent huge pages (glibc.malloc.hugetlb=1; VISMAP_HUGETLB=0: off)");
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
