// StopState: how stop() of an app object reaches its run() and helper
// threads (the pattern of Fast DDS's examples: stop() sets the state and
// notifies a condition variable; run() waits on it). Every wait of an app
// goes through it - WaitFor, WaitUntil, and Backoff::Wait or SleepFor with
// token() - so Stop() ends each at once, and no thread sleeps or spins to
// find out. A wait on something else, such as a DDS reader's WaitSet, is
// woken by a std::stop_callback on token() (e.g. one calling the reader's
// Wake()). Other state that a waiter cares about can change under the same
// lock with Notify(), which wakes it too (a helper thread handing over a
// command).
//
// SleepFor is the same interruptible wait for any std::stop_token, such as a
// std::jthread's own.
// Thread-safety: every method may be called from any thread. The state that
// ready() and change() touch is guarded by the StopState's mutex, which no
// caller can name, so the compiler does not check it (common/base/mutex.h).
#pragma once

#include <chrono>
#include <condition_variable>
#include <stop_token>

#include "common/base/mutex.h"

namespace airdrop {

// Sleeps up to `duration`, returning early once `token` is stopped. Returns
// false if it was stopped (at once if it already was), true if the time
// passed.
inline bool SleepFor(std::chrono::nanoseconds duration, const std::stop_token& token) {
  if (token.stop_requested()) return false;
  // Nothing is guarded: the mutex only pairs the wait with the token's
  // wake-up (std::condition_variable_any takes a Mutex itself).
  Mutex mutex;
  std::condition_variable_any cv;
  MutexLock lock(mutex);
  cv.wait_for(mutex, token, duration, [] { return false; });
  return !token.stop_requested();
}

class StopState {
 public:
  using Clock = std::chrono::steady_clock;

  StopState() = default;
  StopState(const StopState&) = delete;
  StopState& operator=(const StopState&) = delete;

  // Sets the state (stopped() is true from here on), runs the stop callbacks
  // registered on token() and wakes every wait. Idempotent.
  void Stop() EXCLUDES(mutex_) {
    source_.request_stop();
    // A waiter between its check of the state and its wait holds the mutex:
    // taking it here means the notification cannot fall into that gap.
    { MutexLock lock(mutex_); }
    cv_.NotifyAll();
  }
  bool stopped() const { return source_.stop_requested(); }
  // Stopped by Stop(): for std::stop_callback, Backoff::Wait and SleepFor.
  std::stop_token token() const { return source_.get_token(); }

  // Waits until `deadline` or Stop(). Returns false if stopped.
  bool WaitUntil(Clock::time_point deadline) EXCLUDES(mutex_) {
    WaitUntil(deadline, [] { return false; });
    return !stopped();
  }
  // Waits up to `duration` or until Stop(). Returns false if stopped.
  bool WaitFor(Clock::duration duration) EXCLUDES(mutex_) {
    return WaitUntil(Clock::now() + duration);
  }
  // Waits until `ready()` (called with the lock held), Stop() or `deadline`.
  // Returns ready(). State that ready() reads must change under Notify().
  template <typename Ready>
  bool WaitUntil(Clock::time_point deadline, Ready ready) EXCLUDES(mutex_) {
    MutexLock lock(mutex_);
    cv_.WaitUntil(mutex_, deadline, [&] { return stopped() || ready(); });
    return ready();
  }

  // Runs `change` with the lock held, then wakes every wait to re-check.
  template <typename Change>
  void Notify(Change change) EXCLUDES(mutex_) {
    {
      MutexLock lock(mutex_);
      change();
    }
    cv_.NotifyAll();
  }

 private:
  std::stop_source source_;  // thread-safe itself
  Mutex mutex_;
  CondVar cv_;
};

}  // namespace airdrop
