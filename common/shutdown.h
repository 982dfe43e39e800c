// Process shutdown: SIGINT/SIGTERM set one flag that every loop polls and
// wake a condition variable for sleepers. The only process-wide state of
// the project, because a signal handler can reach nothing else.
// Thread-safety: all functions are safe from any thread; the handler only
// stores to a lock-free atomic.
#pragma once

#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>

namespace airdrop {

class Shutdown {
 public:
  // Routes SIGINT and SIGTERM to Request().
  static void InstallSignalHandlers() {
    std::signal(SIGINT, [](int) { Flag().store(true); });
    std::signal(SIGTERM, [](int) { Flag().store(true); });
  }
  static void Request() { Flag().store(true); }
  static bool Requested() { return Flag().load(); }
  // Sleeps up to `d`, returning early (true) once shutdown is requested.
  static bool SleepFor(std::chrono::nanoseconds d) {
    const auto until = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < until) {
      if (Requested()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return Requested();
  }

 private:
  static std::atomic<bool>& Flag() {
    static std::atomic<bool> flag{false};
    static_assert(std::atomic<bool>::is_always_lock_free);
    return flag;
  }
};

}  // namespace airdrop
