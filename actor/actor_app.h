// airdrop-actor's logic: a RolloutWorker whose transitions, episode results
// and status go out over DDS, and whose policy follows the learner's weights.
// It starts once a replay service and a learner are matched (so nothing is
// published into the void), publishes lossless batches (a refused write is
// back-pressure: it retries, it never drops), applies the newest weights
// whose shapes match (others are rejected and counted), and stops on the
// learner's Control stop or a signal, writing DIR/actor-<i>.json.
// Thread-safety: Run() blocks its thread; one call per object.
#pragma once

#include <string>

#include "common/proto/config.pb.h"

namespace airdrop {

struct ActorOptions {
  int index = 0;
  int domain = 0;
  std::string qos_file;
  std::string out_dir;          // summary file; empty = none
  double noise_scale = 1.0;     // multiplies noise.sigma (Ape-X style per-actor exploration)
  int publish_batch = 0;        // transitions per message; 0 = replay.batch_size
  double match_timeout_s = 60;  // wait for replay and learner this long
};

// Returns the process exit code.
int RunActor(const config::RunConfig& cfg, const ActorOptions& options);

}  // namespace airdrop
