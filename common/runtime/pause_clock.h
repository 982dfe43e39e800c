// PauseClock: tells a process that was paused (SIGSTOP, a frozen VM) from
// one whose main loop was only held up (a slow call, a starved core). A
// thread of its own wakes every `tick`; TakeLongestStop() returns the
// longest time between two of its wakes (or since its last wake) since the
// previous call. A stopped process stops that thread too, so the value is
// the length of the pause; a blocked main loop leaves it near `tick`.
//
// PeerWatch uses it: only a real pause longer than the DDS lease means that
// the peers removed this participant, so only that one makes it rejoin.
// Thread-safety: TakeLongestStop() from one thread at a time.
#pragma once

#include <atomic>
#include <chrono>
#include <thread>

namespace airdrop {

class PauseClock {
 public:
  explicit PauseClock(std::chrono::milliseconds tick = std::chrono::milliseconds(50));
  ~PauseClock() = default;  // the jthread stops and joins
  PauseClock(const PauseClock&) = delete;
  PauseClock& operator=(const PauseClock&) = delete;

  // Seconds: the longest gap between the clock thread's wakes since the
  // previous call, counting the one still open now.
  double TakeLongestStop();

 private:
  static int64_t NowNs();
  void Tick(const std::stop_token& token);

  std::chrono::milliseconds tick_;
  std::atomic<int64_t> last_wake_ns_;
  std::atomic<int64_t> longest_ns_{0};
  std::jthread thread_;  // last: started once the members above exist
};

}  // namespace airdrop
