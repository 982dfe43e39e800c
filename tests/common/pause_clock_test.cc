#include "common/runtime/pause_clock.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

namespace airdrop {
namespace {

using std::chrono::milliseconds;

TEST(PauseClockTest, ABlockedCallerIsNotAPause) {
  PauseClock clock(milliseconds(10));
  std::this_thread::sleep_for(milliseconds(600));  // the caller's loop is held up
  EXPECT_LT(clock.TakeLongestStop(), 0.4) << "the clock thread ran all along";
}

TEST(PauseClockTest, TakingResetsTheLongestStop) {
  PauseClock clock(milliseconds(10));
  std::this_thread::sleep_for(milliseconds(50));
  const double first = clock.TakeLongestStop();
  EXPECT_GT(first, 0.0);
  EXPECT_LT(clock.TakeLongestStop(), 0.4);
}

// A stopped process (SIGSTOP) stops the clock's thread too: the child
// measures its own pause after SIGCONT.
TEST(PauseClockTest, AStoppedProcessSeesItsPause) {
  int ready[2];
  int go[2];
  int result[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(go), 0);
  ASSERT_EQ(::pipe(result), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    PauseClock clock(milliseconds(10));
    std::this_thread::sleep_for(milliseconds(50));
    (void)clock.TakeLongestStop();
    char c = 'r';
    if (::write(ready[1], &c, 1) != 1) ::_exit(2);
    if (::read(go[0], &c, 1) != 1) ::_exit(3);
    const double stopped = clock.TakeLongestStop();
    if (::write(result[1], &stopped, sizeof(stopped)) != sizeof(stopped)) ::_exit(4);
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ASSERT_EQ(::kill(child, SIGSTOP), 0);
  std::this_thread::sleep_for(milliseconds(800));
  ASSERT_EQ(::kill(child, SIGCONT), 0);
  c = 'g';
  ASSERT_EQ(::write(go[1], &c, 1), 1);
  double stopped = 0;
  ASSERT_EQ(::read(result[0], &stopped, sizeof(stopped)), static_cast<ssize_t>(sizeof(stopped)));
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_GE(stopped, 0.7) << "the child was stopped for 0.8 s";
  EXPECT_LT(stopped, 5.0);
}

}  // namespace
}  // namespace airdrop
