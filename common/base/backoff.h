// Backoff: the bounded exponential delays between retries of a refused
// operation (a DDS write refused as back-pressure): 100 us, doubling, at
// most 20 ms per attempt, so a short refusal costs little and a long one does
// not spin. The waits observe a stop: Wait(token) and RetryWithBackoff return
// at once when the token is stopped (an app's StopState::token(), or a
// std::jthread's own), so no retry loop outlives a stop by more than the
// attempt in progress.
// Value type; one per retry loop; not thread-safe.
#pragma once

#include <algorithm>
#include <chrono>
#include <stop_token>

#include "common/base/stop_state.h"

namespace airdrop {

class Backoff {
 public:
  static constexpr std::chrono::microseconds kFirst{100};
  static constexpr std::chrono::microseconds kMax{20000};

  Backoff() = default;
  // Delays from `first`, doubling, capped at `max`.
  Backoff(std::chrono::microseconds first, std::chrono::microseconds max)
      : first_(first), max_(std::max(first, max)), delay_(first) {}

  // The delay before the next attempt: the current one; doubles it (up to
  // the cap) for the one after.
  std::chrono::microseconds Next() {
    const auto d = delay_;
    delay_ = std::min(delay_ * 2, max_);
    return d;
  }
  // Back to the first delay (after a success, for a loop that goes on).
  void Reset() { delay_ = first_; }

  // Waits the next delay, returning early once `token` is stopped. Returns
  // false if it was stopped.
  bool Wait(const std::stop_token& token) { return SleepFor(Next(), token); }

 private:
  std::chrono::microseconds first_ = kFirst;
  std::chrono::microseconds max_ = kMax;
  std::chrono::microseconds delay_ = kFirst;
};

// Calls attempt() until it returns true. Between two attempts it calls
// between(), which returns false to give up (e.g. the peer is gone; it may
// also keep a heartbeat going), then waits the next delay of `backoff`.
// Returns whether an attempt succeeded: false once `token` is stopped (the
// wait returns at once) or between() gave up.
template <typename Attempt, typename Between>
bool RetryWithBackoff(Attempt&& attempt, Between&& between, const std::stop_token& token,
                      Backoff backoff = Backoff()) {
  while (!attempt()) {
    if (token.stop_requested() || !between() || !backoff.Wait(token)) return false;
  }
  return true;
}

}  // namespace airdrop
