// Backoff: the bounded exponential wait between retries of a refused
// operation (a DDS write refused as back-pressure): 100 us, doubling, at
// most 20 ms, so a short refusal costs little and a long one does not spin.
// Value type; one per retry loop; not thread-safe.
#pragma once

#include <algorithm>
#include <chrono>
#include <thread>

namespace airdrop {

class Backoff {
 public:
  // Sleeps the current delay, then doubles it (up to the cap).
  void Wait() {
    std::this_thread::sleep_for(delay_);
    delay_ = std::min(delay_ * 2, kMax);
  }

 private:
  static constexpr std::chrono::microseconds kMax{20000};
  std::chrono::microseconds delay_{100};
};

}  // namespace airdrop
