// airdrop-replay's logic: the central prioritised replay service, an app
// object with three std::jthreads besides the one that calls run():
//  - ingest: takes transition batches, places them in their actor
//    incarnation's stream (replay/stream_ledger.h: in sequence, held
//    already, overlapping, a gap), validates them (replay/batch_checks.h:
//    task, shapes, finite values, bounds; a bad batch from any participant
//    is rejected and counted, never stored), and inserts them when the rate
//    limiter allows. While the
//    limiter says no, it takes nothing more, so the backlog stays in DDS and
//    the actors feel back-pressure instead of losing data.
//  - serve: applies priority updates, and answers each sample request when
//    the limiter allows (k samples per K inserts over all actors), with
//    importance weights for beta = beta0 + increment * batches served.
//  - control: takes the learner's Control commands and hands them to run().
//  - run() itself waits on its condition variable (common/base/stop_state.h) for
//    a command, stop() or the next periodic duty: it publishes status (the
//    heartbeat) every 250 ms, watches the learner's and actors' heartbeats
//    (logs a loss once; exits 4 after peer_timeout_s), and checkpoints the
//    table, the per-actor-incarnation streams and its counters to
//    DIR/replay-checkpoint.pb (atomically, the previous one kept as .prev)
//    every schedule.checkpoint_period_s, when the learner asks
//    (CONTROL_CHECKPOINT) and at stop. On CONTROL_STOP (or stop(), a signal)
//    it stops serving, drains what actors already sent (stored without the
//    limiter: accepted data is never lost; at most drain_max_s), and writes
//    DIR/replay.json.
//  - with resume, it first restores DIR/replay-checkpoint.pb (or its .prev
//    if the newest is corrupt). Batches an actor sent to an earlier replay
//    incarnation after its last checkpoint show up as a gap in that actor's
//    stream and are counted as dropped ("lost with a replay restart").
// Exit codes: 0 the learner's stop, 1 error (a failed checkpoint), 2 bad
// configuration or checkpoint, 4 a peer missing for peer_timeout_s, 75
// rejoin (dds::kRejoinExitCode), 130 stop() (a signal).
// Thread-safety: run() blocks its thread and is called once; stop() may be
// called from any thread, before or during run().
#pragma once

#include <string>

#include "common/base/stop_state.h"
#include "common/proto/config.pb.h"
#include "common/runtime/process_options.h"

namespace airdrop {

struct ReplayServiceOptions {
  // out_dir: replay.json and replay-checkpoint.pb; resume: restore
  // DIR/replay-checkpoint.pb first; peer_timeout_s: exit 4 when the learner
  // or every actor is missing this long.
  ProcessOptions process;
  double drain_idle_s = 1.0;  // after stop: quiet time that ends the drain
  double drain_max_s = 10.0;  // after stop: longest drain (enforced)
};

class ReplayService {
 public:
  ReplayService(const config::RunConfig& cfg, const ReplayServiceOptions& options);
  ~ReplayService();
  ReplayService(const ReplayService&) = delete;
  ReplayService& operator=(const ReplayService&) = delete;

  // Serves until the learner's stop, stop(), a peer timeout or an error,
  // then drains, checkpoints and writes its summary. Returns the exit code.
  int run();
  // Ends run() as a signal does: the same orderly stop as the learner's
  // (drain, checkpoint, replay.json), and run() returns 130.
  void stop() { stop_.Stop(); }

 private:
  class Session;  // the table, the DDS entities and the threads of one run()

  const config::RunConfig cfg_;
  const ReplayServiceOptions options_;
  StopState stop_;
};

}  // namespace airdrop
