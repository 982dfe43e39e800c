// ProcessOptions: what every process of the cluster is told on its command
// line besides its run configuration (common/config/config.h): where it
// meets the others (DDS domain, QoS file, run id, transports and discovery,
// security), where it writes, whether it resumes, and how long it waits for
// a missing peer. One struct, embedded as `process` in each app's options
// (ActorOptions, LearnerOptions, ReplayServiceOptions), and filled by one
// set of flags (cli::ProcessFlags, common/runtime/cli.h).
// Value type; no synchronisation. RunIdProblem is a pure function.
#pragma once

#include <string>

#include "common/runtime/network_options.h"

namespace airdrop {

struct ProcessOptions {
  int domain = 0;                  // DDS domain id, 0..232
  std::string qos_file;            // Fast DDS XML profiles; empty: the default search
  std::string out_dir;             // where the process writes (summaries, checkpoints)
  double peer_timeout_s = 300;     // give up (exit 4) on a peer it needs missing this long
  bool resume = false;             // continue the run in out_dir from its last checkpoint
  std::string run_id = "default";  // DDS partition airdrop.<run_id>; only members count
  bool secure = false;             // DDS Security with this role's identity
  std::string security_dir;        // empty with secure: dds::DefaultSecurityDir()
  NetworkOptions network;          // transports, discovery, statistics
};

// Why `run_id` cannot name a run, or "" if it can: a run id is 1..64
// letters, digits, '_', '-' and '.', so that it fits a DDS partition name
// (airdrop.<run_id>) and a file name. The reason names the culprit, e.g.
// "run id 'run/1' has the character '/'; use letters, digits, '_', '-' and '.'".
std::string RunIdProblem(const std::string& run_id);

}  // namespace airdrop
