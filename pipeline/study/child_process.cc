#include "pipeline/study/child_process.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "pipeline/core/errors.h"

namespace vismap::study {

std::string SelfExecutable() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  VISMAP_CHECK(!ec, "readlink /proc/self/exe: " << ec.message());
  return exe.string();
}

pid_t StartChild(const std::vector<std::string>& argv, const std::string& log_path) {
  VISMAP_CHECK(!argv.empty(), "a program to start");
  std::filesystem::create_directories(std::filesystem::path(log_path).parent_path());
  const int log = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) ThrowInputError(log_path, 0, std::string("cannot open the log: ") + std::strerror(errno));
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(log);
    VISMAP_CHECK(false, "fork: " << std::strerror(errno));
  }
  if (pid == 0) {  // the child: only async-signal-safe calls until exec
    const int null_in = open("/dev/null", O_RDONLY);
    if (null_in >= 0) dup2(null_in, 0);
    dup2(log, 1);
    dup2(log, 2);
    execv(args[0], args.data());
    const char message[] = "vismap: error: cannot start the child process\n";
    (void)!write(2, message, sizeof(message) - 1);
    _exit(127);
  }
  close(log);
  return pid;
}

ChildExit WaitChild(pid_t pid) {
  ChildExit e;
  int status = 0;
  pid_t got;
  do {
    got = waitpid(pid, &status, 0);
  } while (got < 0 && errno == EINTR);
  VISMAP_CHECK(got > 0, "waitpid: " << std::strerror(errno));
  e.pid = got;
  if (WIFEXITED(status)) {
    e.exit_code = WEXITSTATUS(status);
    if (e.exit_code != 0) e.what = "exit " + std::to_string(e.exit_code);
  } else if (WIFSIGNALED(status)) {
    e.exit_code = 128 + WTERMSIG(status);
    e.what = "killed by signal " + std::to_string(WTERMSIG(status));
  }
  return e;
}

ChildExit RunAttached(const std::vector<std::string>& argv) {
  VISMAP_CHECK(!argv.empty(), "a program to start");
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::fflush(nullptr);  // our buffered output before the child's
  const pid_t pid = fork();
  VISMAP_CHECK(pid >= 0, "fork: " << std::strerror(errno));
  if (pid == 0) {
    execv(args[0], args.data());
    const char message[] = "vismap: error: cannot start the child process\n";
    (void)!write(2, message, sizeof(message) - 1);
    _exit(127);
  }
  return WaitChild(pid);
}

std::string ErrorLineOfLog(const std::string& log_path) {
  std::ifstream in(log_path);
  std::string line, last, error;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.rfind("vismap: error:", 0) == 0 || line.rfind("vismap: internal error:", 0) == 0) error = line;
  }
  return error.empty() ? last : error;
}

FileLock::FileLock(const std::string& path) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) ThrowInputError(path, 0, std::string("cannot open the lock file: ") + std::strerror(errno));
  while (flock(fd_, LOCK_EX) != 0) {
    if (errno != EINTR) ThrowInputError(path, 0, std::string("cannot lock: ") + std::strerror(errno));
  }
}

FileLock::~FileLock() {
  if (fd_ >= 0) close(fd_);  // closing releases the lock
}

std::string ShellQuote(const std::string& text) {
  bool plain = !text.empty();
  for (char c : text) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      std::strchr("-_./=:,+@%", c) != nullptr;
    plain = plain && safe;
  }
  if (plain) return text;
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace vismap::study
