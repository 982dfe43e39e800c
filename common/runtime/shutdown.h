// Process shutdown of every long-running program (airdrop-actor,
// airdrop-learner, airdrop-replay, airdrop-spy, airdrop-train): SIGINT and
// SIGTERM end the app object through its stop().
//
// No signal handler runs. RunApp blocks both signals before it starts any
// thread (every thread inherits the mask; Fast DDS starts its threads later,
// inside run()), runs app.run() on a std::jthread, and takes the signals
// synchronously with sigwait() on the calling thread. Outside signal context
// it may do what a handler may not: the first signal calls app.stop(), which
// sets the app's state and notifies the condition variable that run() waits
// on (common/base/stop_state.h), so the app wakes at once. (A handler may only
// store to a lock-free atomic, which a thread waiting on a condition
// variable would not notice.) Later signals change nothing: the app finishes
// its orderly stop (drain, checkpoint, exit summary). When run() returns, its
// thread wakes the waiting one with SIGUSR1, sent to that thread alone.
// The signals stay blocked afterwards, so one arriving as the process exits
// does not replace run()'s exit code.
//
// Thread-safety: call RunApp once, from main, while no other thread exists.
#pragma once

#include <concepts>
#include <functional>

namespace airdrop {

// An app object: run() blocks until the app is done and returns the process
// exit code; stop() may be called from any thread, before or during run().
template <typename App>
concept StoppableApp = requires(App& app) {
  { app.run() } -> std::convertible_to<int>;
  app.stop();
};

// Runs `run` on a std::jthread until it returns, turning the first SIGINT or
// SIGTERM into one call of `stop` (on the calling thread). Returns run's
// result (1 if it threw).
int RunUntilStopped(const std::function<int()>& run, const std::function<void()>& stop);

template <StoppableApp App>
int RunApp(App& app) {
  return RunUntilStopped([&app] { return static_cast<int>(app.run()); }, [&app] { app.stop(); });
}

}  // namespace airdrop
