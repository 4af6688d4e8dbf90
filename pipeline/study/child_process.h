// Child processes of `vismap study`: every run and every rendering is the same binary
// (/proc/self/exe) started with an argument list, its stdout and stderr in a log file.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace vismap::study {

// The absolute path of this executable (readlink /proc/self/exe).
std::string SelfExecutable();

// Starts `argv` (argv[0] is the program path) with stdout and stderr appended to `log_path`
// (created, parent folder included) and stdin from /dev/null; returns its pid.
pid_t StartChild(const std::vector<std::string>& argv, const std::string& log_path);

struct ChildExit {
  pid_t pid = -1;
  int exit_code = 0;  // the child's exit code, or 128 + signal when a signal ended it
  std::string what;   // "" on exit 0; else "exit N" or "killed by signal N"
};
// Runs `argv` with this process's stdin, stdout and stderr; returns its exit (WaitChild's).
// Waits for any child of this process (pid -1) or for `pid`.
ChildExit WaitChild(pid_t pid = -1);
// Runs `argv` with this process's stdin, stdout and stderr and waits for it.
ChildExit RunAttached(const std::vector<std::string>& argv);

// The line that says why a child failed: the last "vismap: error:" / "vismap: internal error:"
// line of its log, else the log's last non-empty line ("" when there is none).
std::string ErrorLineOfLog(const std::string& log_path);

// Holds an exclusive flock(2) on `path` (created) while alive: renderings of one dataset by
// concurrent `vismap study run` processes (GNU parallel, Slurm tasks) take turns.
class FileLock {
 public:
  explicit FileLock(const std::string& path);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

// A shell word for `text` ('...' with ' escaped), for the exported job lists.
std::string ShellQuote(const std::string& text);

}  // namespace vismap::study
