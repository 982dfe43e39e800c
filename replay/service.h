// airdrop-replay's logic: the central prioritised replay service.
//  - ingest thread: takes transition batches, validates them (task, shapes,
//    finite values; a bad batch from any participant is rejected and
//    counted, never stored), and inserts them when the rate limiter allows.
//    While the limiter says no, it takes nothing more, so the backlog stays in
//    DDS and the actors feel back-pressure instead of losing data.
//  - serve thread: applies priority updates, and answers each sample request
//    when the limiter allows (k samples per K inserts over all actors),
//    with importance weights for beta = beta0 + increment * batches served.
//  - main thread: publishes status (the heartbeat) every 250 ms, watches
//    the learner's and actors' heartbeats (logs a loss once; exits 4 after
//    peer_timeout_s), and checkpoints the table, the per-actor-incarnation
//    streams and its counters to DIR/replay-checkpoint.pb (atomically, the
//    previous one kept as .prev) every schedule.checkpoint_period_s, when the
//    learner asks (Control command 2) and at stop. On Control stop (or a
//    signal) stops serving, drains what actors already sent (stored without
//    the limiter: accepted data is never lost; at most drain_max_s), and
//    writes DIR/replay.json.
//  - with resume, it first restores DIR/replay-checkpoint.pb (or its .prev
//    if the newest is corrupt). Batches an actor sent to an earlier replay
//    incarnation after its last checkpoint show up as a gap in that actor's
//    stream and are counted as dropped ("lost with a replay restart").
// Thread-safety: RunReplayService blocks its thread.
#pragma once

#include <string>

#include "common/network_options.h"
#include "common/proto/config.pb.h"

namespace airdrop {

struct ReplayServiceOptions {
  int domain = 0;
  std::string qos_file;
  std::string out_dir;
  double drain_idle_s = 1.0;       // after stop: quiet time that ends the drain
  double drain_max_s = 10.0;       // after stop: longest drain (enforced)
  double peer_timeout_s = 300;     // exit 4 when the learner or every actor is missing this long
  bool resume = false;             // restore DIR/replay-checkpoint.pb first
  std::string run_id = "default";  // DDS partition airdrop.<run_id>; members only
  bool secure = false;             // DDS Security with this role's identity
  std::string security_dir;        // empty: dds::DefaultSecurityDir()
  NetworkOptions network;          // transports, discovery, statistics
};

int RunReplayService(const config::RunConfig& cfg, const ReplayServiceOptions& options);

}  // namespace airdrop
