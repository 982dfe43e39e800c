#include "common/runtime/pause_clock.h"

#include <algorithm>

#include "common/base/stop_state.h"

namespace airdrop {

PauseClock::PauseClock(std::chrono::milliseconds tick)
    : tick_(tick),
      last_wake_ns_(NowNs()),
      thread_([this](const std::stop_token& token) { Tick(token); }) {}

int64_t PauseClock::NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void PauseClock::Tick(const std::stop_token& token) {
  while (SleepFor(tick_, token)) {
    const int64_t now = NowNs();
    const int64_t gap = now - last_wake_ns_.exchange(now);
    int64_t longest = longest_ns_.load();
    while (gap > longest && !longest_ns_.compare_exchange_weak(longest, gap)) {
    }
  }
}

double PauseClock::TakeLongestStop() {
  const int64_t open = NowNs() - last_wake_ns_.load();
  const int64_t longest = std::max(longest_ns_.exchange(0), open);
  return static_cast<double>(longest) * 1e-9;
}

}  // namespace airdrop
