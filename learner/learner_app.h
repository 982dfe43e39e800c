// airdrop-learner's logic: a LearnerLoop (learner/learner_loop.h, shared
// with the in-process trainer) fed over DDS. It requests sampled batches from
// the replay service (two in flight, so the network round trip overlaps the
// update), runs the DDPG update, returns the new priorities, publishes
// versioned actor weights (with its incarnation, so actors take a restarted
// learner's weights at once) every `weights_period` updates, and logs every
// episode the actors report. It checkpoints on the loop's schedule and asks
// the replay to checkpoint too (Control command 2). It publishes its status
// (heartbeat) every 250 ms and watches the replay's and actors'; while the
// replay is lost it asks for nothing and re-sends its requests when the
// replay is back. At the episode budget it publishes Control stop (command 1)
// and writes the final checkpoint, policy.pb, config.txt and learner.json.
// With resume it continues from the run folder's checkpoint.
// Exit codes: 0 done, 1 error, 2 bad configuration or checkpoint, 4 a peer
// missing for peer_timeout_s (checkpoint written first), 130 signal.
// Thread-safety: RunLearner blocks its thread.
#pragma once

#include <cstdlib>
#include <string>

#include "common/network_options.h"
#include "common/proto/config.pb.h"

namespace airdrop {

struct LearnerOptions {
  int domain = 0;
  std::string qos_file;
  std::string out_dir = ".";
  int weights_period = 1;  // updates between weight broadcasts (at most one per sample batch)
  double weights_min_interval_s = 0.005;  // and at least this long between two broadcasts
  // Minibatches asked for per sample request (the replay answers with as
  // many as its rate limiter allows, at least one): fewer, larger messages.
  int minibatches_per_request = 4;
  int requests_in_flight = 2;    // sample requests outstanding: the round trips overlap the updates
  double progress_period_s = 2;  // progress line period
  int actors = 0;                // expected actors (for the progress line only)
  double peer_timeout_s = 300;   // exit 4 when the replay or every actor is missing this long
  bool resume = false;           // continue the run in out_dir from its checkpoint
  std::string run_id = "default";  // DDS partition airdrop.<run_id>; members only
  bool secure = false;             // DDS Security with this role's identity
  std::string security_dir;        // empty: dds::DefaultSecurityDir()
  NetworkOptions network;          // transports, discovery, statistics
};

int RunLearner(const config::RunConfig& cfg, const LearnerOptions& options);

}  // namespace airdrop
