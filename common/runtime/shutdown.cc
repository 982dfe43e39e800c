#include "common/runtime/shutdown.h"

#include <pthread.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <exception>
#include <thread>

namespace airdrop {

int RunUntilStopped(const std::function<int()>& run, const std::function<void()>& stop) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGUSR1);  // run() returned
  // The default action, not "ignore": a shell starts a background job with
  // SIGINT ignored, and an ignored signal may be discarded even while
  // blocked. Blocked in every thread, the default action never runs.
  struct sigaction default_action = {};
  default_action.sa_handler = SIG_DFL;
  sigemptyset(&default_action.sa_mask);
  sigaction(SIGINT, &default_action, nullptr);
  sigaction(SIGTERM, &default_action, nullptr);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::atomic<bool> done{false};
  int code = 1;
  const pthread_t waiter = pthread_self();
  std::jthread app([&] {
    try {
      code = run();
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      code = 1;
    }
    done.store(true);
    pthread_kill(waiter, SIGUSR1);
  });

  bool stopping = false;
  while (!done.load()) {
    int signal_number = 0;
    if (sigwait(&signals, &signal_number) != 0) continue;
    // SIGUSR1: run() returned (the loop ends), or someone else's (ignored).
    if (signal_number == SIGUSR1 || stopping) continue;
    stopping = true;
    stop();
  }
  app.join();
  return code;
}

}  // namespace airdrop
