// airdrop-learner's logic: requests sampled batches from the replay service
// (two in flight, so the network round trip overlaps the update), runs the
// DDPG update, returns the new priorities, publishes versioned actor weights
// every `weights_period` updates, logs every episode the actors report, and
// at the episode budget publishes Control stop and writes metrics.csv,
// validation.csv, checkpoint.pb, policy.pb and learner.json into DIR.
// Thread-safety: Run() blocks; one call per object.
#pragma once

#include <string>

#include "common/proto/config.pb.h"

namespace airdrop {

struct LearnerOptions {
  int domain = 0;
  std::string qos_file;
  std::string out_dir = ".";
  int weights_period = 1;        // updates between weight broadcasts
  int requests_in_flight = 2;
  double progress_period_s = 2;  // progress line period
  int actors = 0;                // expected actors (for the progress line only)
};

int RunLearner(const config::RunConfig& cfg, const LearnerOptions& options);

}  // namespace airdrop
