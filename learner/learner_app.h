// airdrop-learner's logic: a LearnerLoop (learner/learner_loop.h, shared
// with the in-process trainer) fed over DDS. It requests sampled batches from
// the replay service (two in flight, so the network round trip overlaps the
// update), runs the DDPG update, returns the new priorities, publishes
// versioned actor weights (with its incarnation, so actors take a restarted
// learner's weights at once) every `weights_period` updates, and logs every
// episode the actors report. It checkpoints on the loop's schedule and asks
// the replay to checkpoint too (Control CONTROL_CHECKPOINT). It publishes its
// status (heartbeat) every 250 ms and watches the replay's and actors'; while
// the replay is lost it asks for nothing and re-sends its requests when the
// replay is back. At the episode budget it publishes Control CONTROL_STOP
// and writes the final checkpoint, policy.pb, config.txt and learner.json.
// With resume it continues from the run folder's checkpoint.
// Exit codes: 0 done, 1 error, 2 bad configuration or checkpoint, 4 a peer
// missing for peer_timeout_s (checkpoint written first), 75 rejoin
// (dds::kRejoinExitCode, checkpoint written first), 130 stop() (a signal).
// Thread-safety: run() blocks its thread and is called once; stop() may be
// called from any thread, before or during run().
#pragma once

#include <string>

#include "common/base/stop_state.h"
#include "common/proto/config.pb.h"
#include "common/runtime/process_options.h"

namespace airdrop {

// The learner's ProcessOptions default: out_dir is the current folder.
inline ProcessOptions LearnerProcessDefaults() {
  ProcessOptions process;
  process.out_dir = ".";
  return process;
}

struct LearnerOptions {
  // out_dir: the run folder (metrics, checkpoints, policy, learner.json);
  // peer_timeout_s: exit 4 when the replay or every actor is missing this long.
  ProcessOptions process = LearnerProcessDefaults();
  int weights_period = 1;  // updates between weight broadcasts (at most one per sample batch)
  double weights_min_interval_s = 0.005;  // and at least this long between two broadcasts
  // Minibatches asked for per sample request (the replay answers with as
  // many as its rate limiter allows, at least one): fewer, larger messages.
  int minibatches_per_request = 4;
  int requests_in_flight = 2;    // sample requests outstanding: the round trips overlap the updates
  double progress_period_s = 2;  // progress line period
  int actors = 0;                // expected actors (for the progress line only)
};

class LearnerApp {
 public:
  LearnerApp(const config::RunConfig& cfg, const LearnerOptions& options);
  ~LearnerApp();
  LearnerApp(const LearnerApp&) = delete;
  LearnerApp& operator=(const LearnerApp&) = delete;

  // Trains to the episode budget (or until stop(), a peer timeout or an
  // error), then finishes the run's files. Returns the process exit code.
  int run();
  // Ends run() as a signal does: training stops at once; the final
  // checkpoint, policy and learner.json are still written (so --resume
  // continues from there), and run() returns 130.
  void stop() { stop_.Stop(); }

 private:
  class Session;  // the DDS entities and the state of one run()

  const config::RunConfig cfg_;
  const LearnerOptions options_;
  StopState stop_;
};

}  // namespace airdrop
