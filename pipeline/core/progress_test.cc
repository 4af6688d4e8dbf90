#include "pipeline/core/progress.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "pipeline/core/log.h"

namespace vismap {
namespace {

// Expected texts worked out by hand from the counts and times given.
TEST(FormatProgressLine, RateAndEtaFromCountsAndTime) {
  // 1234 frames in 30 s = 41.13 frames/s; 4346 left / 41.13 = 105.7 s -> 1:46.
  EXPECT_EQ(FormatProgressLine("track", 1234, 5580, "frames", 30.0),
            "track  1234/5580 frames  41.1 frames/s  ETA 1:46");
  // 10 in 10 s = 1.0/s; 9990 left = 2 h 46 min 30 s.
  EXPECT_EQ(FormatProgressLine("synth icg", 10, 10000, "frames", 10.0),
            "synth icg  10/10000 frames  1.0 frames/s  ETA 2:46:30");
  EXPECT_EQ(FormatProgressLine("loops", 3, 8, "keyframes", 1.5),
            "loops  3/8 keyframes  2.0 keyframes/s  ETA 0:03");
}

TEST(FormatProgressLine, NoRateBeforeTheFirstUnit) {
  EXPECT_EQ(FormatProgressLine("features", 0, 100, "frames", 4.0),
            "features  0/100 frames  0.0 frames/s  ETA --:--");
  EXPECT_EQ(FormatProgressLine("features", 5, 100, "frames", 0.0),
            "features  5/100 frames  0.0 frames/s  ETA --:--");
}

TEST(FormatProgressLine, DoneShowsTheElapsedTime) {
  // 5580 in 125.4 s = 44.50 frames/s, took 2:05.
  EXPECT_EQ(FormatProgressLine("track", 5580, 5580, "frames", 125.4),
            "track  5580/5580 frames  44.5 frames/s  took 2:05");
  // A stage that stopped early (an error) says how long it ran, not an ETA.
  EXPECT_EQ(FormatProgressLine("ba: merge", 45, 100, "loops", 9.0, /*finished=*/true),
            "ba: merge  45/100 loops  5.0 loops/s  took 0:09");
}

TEST(FormatDuration, MinutesThenHours) {
  EXPECT_EQ(FormatDuration(0.4), "0:00");
  EXPECT_EQ(FormatDuration(59.6), "1:00");
  EXPECT_EQ(FormatDuration(3599.4), "59:59");
  EXPECT_EQ(FormatDuration(3600.0), "1:00:00");
  EXPECT_EQ(FormatDuration(-3.0), "0:00");
}

std::string ReadAll(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string text;
  for (int c = std::fgetc(f); c != EOF; c = std::fgetc(f)) text += static_cast<char>(c);
  return text;
}

TEST(Progress, SilentWhenTheStreamIsNotATerminal) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  {
    Progress progress("track", 3, "frames", file);
    EXPECT_FALSE(progress.active());
    for (int i = 0; i < 3; ++i) progress.Tick();
    progress.Done();
  }
  EXPECT_EQ(ReadAll(file), "");
  std::fclose(file);
}

TEST(Progress, SilentOnARedirectedStderr) {
  // As under ctest, CI or `vismap ... 2> log`: stderr is a file.
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO);
  ASSERT_GE(::dup2(::fileno(file), STDERR_FILENO), 0);
  {
    Progress progress("features", 2);
    progress.Tick(2);
  }
  std::fflush(stderr);
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  EXPECT_EQ(ReadAll(file), "");
  std::fclose(file);
}

// A pseudo-terminal stands in for the user's terminal: the line is drawn there (so the silence
// above is the isatty rule, not a Progress that never draws), at most every 200 ms, plus the
// final line.
class ProgressOnATerminal : public ::testing::Test {
 protected:
  void SetUp() override {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
      GTEST_SKIP() << "no pseudo-terminal on this machine";
    const int slave = ::open(::ptsname(master_), O_RDWR | O_NOCTTY);
    if (slave < 0) GTEST_SKIP() << "cannot open the pseudo-terminal's slave";
    terminal_ = ::fdopen(slave, "w");
    ASSERT_NE(terminal_, nullptr);
  }
  void TearDown() override {
    if (terminal_) std::fclose(terminal_);
    if (master_ >= 0) ::close(master_);
    SetVerbosity(Verbosity::kNormal);
  }
  std::string Drain() {
    std::string text;
    char buffer[4096];
    pollfd p{master_, POLLIN, 0};
    while (::poll(&p, 1, 100) > 0 && (p.revents & POLLIN)) {
      const ssize_t n = ::read(master_, buffer, sizeof(buffer));
      if (n <= 0) break;
      text.append(buffer, static_cast<size_t>(n));
    }
    return text;
  }
  static int Count(const std::string& text, const std::string& what) {
    int n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  }
  int master_ = -1;
  std::FILE* terminal_ = nullptr;
};

TEST_F(ProgressOnATerminal, DrawsInPlaceAndThrottled) {
  {
    Progress progress("track", 1000, "frames", terminal_);
    EXPECT_TRUE(progress.active());
    for (int i = 0; i < 1000; ++i) progress.Tick();  // far less than 200 ms: no intermediate line
    progress.Done();
  }
  const std::string text = Drain();
  EXPECT_EQ(Count(text, "\rtrack  "), 1) << text;
  EXPECT_NE(text.find("track  1000/1000 frames  "), std::string::npos) << text;
  EXPECT_NE(text.find("frames/s  took 0:00"), std::string::npos) << text;
}

TEST_F(ProgressOnATerminal, QuietDrawsNothing) {
  SetVerbosity(Verbosity::kQuiet);
  {
    Progress progress("track", 10, "frames", terminal_);
    EXPECT_FALSE(progress.active());
    progress.Tick(10);
  }
  EXPECT_EQ(Drain(), "");
}

}  // namespace
}  // namespace vismap
