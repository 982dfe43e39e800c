// airdrop-actor's logic: a RolloutWorker (common/rl/rollout.h) whose
// transitions, episode results and status go out over DDS, and whose policy
// follows the learner's weights. It starts from the run's initial actor
// (common/rl/networks.h: the learner's, bit for bit, so weight version 0 needs
// no message). It runs only while a replay service and a learner are alive
// (their heartbeats, checked by PeerWatch; a lost peer pauses it within
// 1.5 s, so nothing is published into the void), publishes lossless batches
// (a refused write is back-pressure: it retries with bounded backoff, it
// never drops), applies the newest weights whose shapes match (others are
// rejected and counted; a new learner incarnation's are taken at once), and
// stops on the learner's Control stop or stop(), writing
// DIR/actor-<i>.<incarnation>.json.
// Exit codes: 0 stopped, 1 error, 2 bad options, 4 a peer missing for
// peer_timeout_s, 75 rejoin (dds::kRejoinExitCode), 130 stop() (a signal).
// Thread-safety: run() blocks its thread and is called once; stop() may be
// called from any thread, before or during run().
#pragma once

#include <string>

#include "common/base/stop_state.h"
#include "common/proto/config.pb.h"
#include "common/runtime/process_options.h"

namespace airdrop {

// Transitions per published message by default, in learner batches: 4
// (256 for guidance) rather than 1 cut the cluster's CPU by about a sixth
// (Step 6, docs/scaling.md): fewer messages, acknowledgements and wake-ups.
inline constexpr int kDefaultPublishBatches = 4;

struct ActorOptions {
  ProcessOptions process;  // out_dir: the exit summary's folder (empty: none); resume is
                           // accepted for symmetry (actors keep no state)
  int index = 0;
  double noise_scale = 1.0;  // multiplies noise.sigma (Ape-X style per-actor exploration)
  int publish_batch = 0;  // transitions per message; 0 = kDefaultPublishBatches * replay.batch_size
                          // (capped by replay.max_batch_transitions)
  int restart = 0;        // times this actor index was restarted before (new episodes)
};

class ActorApp {
 public:
  ActorApp(const config::RunConfig& cfg, const ActorOptions& options);
  ~ActorApp();
  ActorApp(const ActorApp&) = delete;
  ActorApp& operator=(const ActorApp&) = delete;

  // Joins the run, acts until the learner's stop, stop(), a peer timeout or
  // an error, then leaves (last batches, acknowledgements, exit summary).
  // Returns the process exit code.
  int run();
  // Ends run() as a signal does: the actor stops stepping at once, still
  // waits a bounded time for the replay to acknowledge what it sent, writes
  // its summary and returns 130 (0 if the learner's stop came first).
  void stop() { stop_.Stop(); }

 private:
  class Session;  // the DDS entities and the state of one run()

  const config::RunConfig cfg_;
  const ActorOptions options_;
  StopState stop_;
};

}  // namespace airdrop
