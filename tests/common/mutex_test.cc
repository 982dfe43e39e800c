// Mutex, MutexLock and CondVar (common/base/mutex.h): the lock excludes, a
// wait returns once its predicate holds or at its deadline, and a Mutex
// serves std::condition_variable_any for waits a stop token ends.
#include "common/base/mutex.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <stop_token>
#include <thread>
#include <vector>

namespace airdrop {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

// A counter and a flag shared by threads, as a class of the project holds them.
class Shared {
 public:
  void Increment() EXCLUDES(mutex_) {
    MutexLock lock(mutex_);
    ++count_;
  }
  int count() const EXCLUDES(mutex_) {
    MutexLock lock(mutex_);
    return count_;
  }
  void Raise() EXCLUDES(mutex_) {
    {
      MutexLock lock(mutex_);
      raised_ = true;
    }
    changed_.NotifyAll();
  }
  bool WaitRaisedFor(milliseconds timeout) EXCLUDES(mutex_) {
    MutexLock lock(mutex_);
    return changed_.WaitFor(mutex_, timeout, [&]() REQUIRES(mutex_) { return raised_; });
  }
  bool WaitRaisedUntil(steady_clock::time_point deadline) EXCLUDES(mutex_) {
    MutexLock lock(mutex_);
    return changed_.WaitUntil(mutex_, deadline, [&]() REQUIRES(mutex_) { return raised_; });
  }

 private:
  mutable Mutex mutex_;
  CondVar changed_;
  int count_ GUARDED_BY(mutex_) = 0;
  bool raised_ GUARDED_BY(mutex_) = false;
};

TEST(Mutex, MutexLockExcludesOtherThreads) {
  Shared shared;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 20000; ++i) shared.Increment();
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(shared.count(), 80000);
}

TEST(CondVar, AWaitForAFalsePredicateTimesOut) {
  Shared shared;
  const auto start = steady_clock::now();
  EXPECT_FALSE(shared.WaitRaisedFor(milliseconds(30)));
  EXPECT_GE(steady_clock::now() - start, milliseconds(30));
  EXPECT_FALSE(shared.WaitRaisedUntil(steady_clock::now() + milliseconds(10)));
}

TEST(CondVar, AWaitReturnsOnceAnotherThreadMakesThePredicateTrue) {
  Shared shared;
  std::thread raiser([&] {
    std::this_thread::sleep_for(milliseconds(20));
    shared.Raise();
  });
  const auto start = steady_clock::now();
  EXPECT_TRUE(shared.WaitRaisedUntil(start + std::chrono::seconds(30)));
  EXPECT_LT(steady_clock::now() - start, std::chrono::seconds(30));
  raiser.join();
  // Already true: no wait at all, even with no time left.
  EXPECT_TRUE(shared.WaitRaisedFor(milliseconds(0)));
}

TEST(Mutex, ServesConditionVariableAnyForAStopTokenWait) {
  Mutex mutex;
  std::condition_variable_any cv;
  std::stop_source source;
  std::thread stopper([&] {
    std::this_thread::sleep_for(milliseconds(20));
    source.request_stop();
  });
  const auto start = steady_clock::now();
  {
    MutexLock lock(mutex);
    EXPECT_FALSE(
        cv.wait_for(mutex, source.get_token(), std::chrono::seconds(30), [] { return false; }));
  }
  EXPECT_LT(steady_clock::now() - start, std::chrono::seconds(30));
  stopper.join();
}

}  // namespace
}  // namespace airdrop
