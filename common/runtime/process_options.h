// ProcessOptions: what every process of the cluster is told on its command
// line besides its run configuration (common/config/config.h): where it
// meets the others (DDS domain, QoS file, run id, transports and discovery,
// security), where it writes, whether it resumes, and how long it waits for
// a missing peer. One struct, embedded as `process` in each app's options
// (ActorOptions, LearnerOptions, ReplayServiceOptions), and filled by one
// set of flags (cli::ProcessFlags, common/runtime/cli.h).
// Value type; no synchronisation.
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

}  // namespace airdrop
