// airdrop-actor's logic: a RolloutWorker whose transitions, episode results
// and status go out over DDS, and whose policy follows the learner's weights.
// It runs only while a replay service and a learner are alive (their
// heartbeats, checked by PeerWatch; a lost peer pauses it within 1.5 s, so
// nothing is published into the void), publishes lossless batches (a refused
// write is back-pressure: it retries with backoff, it never drops), applies
// the newest weights whose shapes match (others are rejected and counted;
// a new learner incarnation's are taken at once), and stops on the learner's
// Control stop or a signal, writing DIR/actor-<i>.<incarnation>.json.
// Exit codes: 0 stopped, 1 error, 4 a peer missing for peer_timeout_s,
// 130 signal.
// Thread-safety: Run() blocks its thread; one call per object.
#pragma once

#include <string>

#include "common/network_options.h"
#include "common/proto/config.pb.h"

namespace airdrop {

// Transitions per published message by default, in learner batches: 4
// (256 for guidance) rather than 1 cut the cluster's CPU by about a sixth
// (Step 6, docs/scaling.md): fewer messages, acknowledgements and wake-ups.
inline constexpr int kDefaultPublishBatches = 4;

struct ActorOptions {
  int index = 0;
  int domain = 0;
  std::string qos_file;
  std::string out_dir;       // summary file; empty = none
  double noise_scale = 1.0;  // multiplies noise.sigma (Ape-X style per-actor exploration)
  int publish_batch = 0;  // transitions per message; 0 = kDefaultPublishBatches * replay.batch_size
                          // (capped by replay.max_batch_transitions)
  double peer_timeout_s = 300;     // exit 4 when the replay or learner is missing this long
  bool resume = false;             // accepted for symmetry: actors keep no state
  std::string run_id = "default";  // DDS partition airdrop.<run_id>; members only
  bool secure = false;             // DDS Security with this role's identity
  std::string security_dir;        // empty: dds::DefaultSecurityDir()
  NetworkOptions network;          // transports, discovery, statistics
  int restart = 0;                 // times this actor index was restarted before (new episodes)
};

// Returns the process exit code.
int RunActor(const config::RunConfig& cfg, const ActorOptions& options);

}  // namespace airdrop
