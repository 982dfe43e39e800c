// common/base/stop_state.h, common/base/backoff.h and common/runtime/shutdown.h: the stop of
// an app object reaches every wait at once, retries back off within their
// cap, and SIGINT/SIGTERM become one call of stop() (no network).
#include "common/base/stop_state.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "common/base/backoff.h"
#include "common/runtime/shutdown.h"

namespace airdrop {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

TEST(StopState, StopEndsAWaitAtOnce) {
  StopState stop;
  std::jthread stopper([&] {
    std::this_thread::sleep_for(milliseconds(20));
    stop.Stop();
  });
  const auto t0 = Clock::now();
  EXPECT_FALSE(stop.WaitFor(seconds(30)));
  EXPECT_LT(SecondsSince(t0), 5.0);
  EXPECT_TRUE(stop.stopped());
  // Stopped: every later wait returns at once, false.
  EXPECT_FALSE(stop.WaitFor(seconds(30)));
  EXPECT_FALSE(SleepFor(seconds(30), stop.token()));
}

TEST(StopState, WaitForTrueWhenTheTimePassed) {
  StopState stop;
  const auto t0 = Clock::now();
  EXPECT_TRUE(stop.WaitFor(milliseconds(20)));
  EXPECT_GE(SecondsSince(t0), 0.019);
  EXPECT_TRUE(SleepFor(milliseconds(1), stop.token()));
}

TEST(StopState, NotifyWakesAPredicateWait) {
  StopState stop;
  bool ready = false;  // changed under Notify only
  std::jthread poster([&] {
    std::this_thread::sleep_for(milliseconds(20));
    stop.Notify([&] { ready = true; });
  });
  const auto t0 = Clock::now();
  EXPECT_TRUE(stop.WaitUntil(Clock::now() + seconds(30), [&] { return ready; }));
  EXPECT_LT(SecondsSince(t0), 5.0);
  EXPECT_FALSE(stop.stopped());
}

TEST(StopState, StopCallbacksWakeOtherWaits) {
  StopState stop;
  std::atomic<int> woken{0};
  {
    std::stop_callback wake(stop.token(), [&] { ++woken; });
    stop.Stop();
    stop.Stop();  // idempotent
  }
  EXPECT_EQ(woken.load(), 1);
}

TEST(Backoff, DoublesUpToItsCap) {
  Backoff b;
  EXPECT_EQ(b.Next(), std::chrono::microseconds(100));
  EXPECT_EQ(b.Next(), std::chrono::microseconds(200));
  for (int i = 0; i < 20; ++i) b.Next();
  EXPECT_EQ(b.Next(), Backoff::kMax);
  b.Reset();
  EXPECT_EQ(b.Next(), Backoff::kFirst);
  Backoff custom(std::chrono::microseconds(10), std::chrono::microseconds(30));
  EXPECT_EQ(custom.Next(), std::chrono::microseconds(10));
  EXPECT_EQ(custom.Next(), std::chrono::microseconds(20));
  EXPECT_EQ(custom.Next(), std::chrono::microseconds(30));
  EXPECT_EQ(custom.Next(), std::chrono::microseconds(30));
}

TEST(Backoff, RetryStopsOnSuccessGiveUpOrStop) {
  StopState stop;
  int attempts = 0;
  EXPECT_TRUE(RetryWithBackoff([&] { return ++attempts == 4; }, [] { return true; }, stop.token()));
  EXPECT_EQ(attempts, 4);

  attempts = 0;
  int between = 0;
  EXPECT_FALSE(RetryWithBackoff([&] { return ++attempts > 100; }, [&] { return ++between < 3; },
                                stop.token()));
  EXPECT_EQ(attempts, 3);

  // A refusal that never ends: the stop ends the retries at once.
  std::jthread stopper([&] {
    std::this_thread::sleep_for(milliseconds(50));
    stop.Stop();
  });
  const auto t0 = Clock::now();
  EXPECT_FALSE(RetryWithBackoff([] { return false; }, [] { return true; }, stop.token()));
  EXPECT_LT(SecondsSince(t0), 5.0);
  Backoff b;
  EXPECT_FALSE(b.Wait(stop.token()));
}

// A minimal app: run() waits for stop() (or 30 s) and says which it was.
struct WaitingApp {
  StopState state;
  std::atomic<int> stops{0};
  int run() {
    kill(getpid(), SIGTERM);  // as `kill <pid>` would
    kill(getpid(), SIGINT);   // a second signal changes nothing
    return state.WaitFor(seconds(30)) ? 0 : 130;
  }
  void stop() {
    ++stops;
    state.Stop();
  }
};

TEST(Shutdown, SignalsBecomeOneStopAndRunsExitCodeIsReturned) {
  WaitingApp app;
  const auto t0 = Clock::now();
  EXPECT_EQ(RunApp(app), 130);
  EXPECT_LT(SecondsSince(t0), 10.0);
  EXPECT_EQ(app.stops.load(), 1);
}

struct QuickApp {
  int run() { return 7; }
  void stop() { ADD_FAILURE() << "stop() without a signal"; }
};

TEST(Shutdown, RunThatEndsByItselfNeedsNoSignal) {
  QuickApp app;
  EXPECT_EQ(RunApp(app), 7);
}

}  // namespace
}  // namespace airdrop
