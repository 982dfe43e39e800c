// airdrop-replay's logic: the central prioritised replay service.
//  - ingest thread: takes transition batches, validates them (task, shapes,
//    finite values; a bad batch from any participant is rejected and
//    counted, never stored), and inserts them when the rate limiter allows.
//    While the limiter says no, it takes nothing more, so the backlog stays in
//    DDS and the actors feel back-pressure instead of losing data.
//  - serve thread: applies priority updates, and answers each sample request
//    when the limiter allows (k samples per K inserts over all actors),
//    with importance weights for beta = beta0 + increment * batches served.
//  - main thread: publishes status every second; on Control stop (or a
//    signal) stops serving, drains what actors already sent (stored without
//    the limiter: accepted data is never lost), and writes DIR/replay.json.
// Thread-safety: Run() blocks; one call per object.
#pragma once

#include <string>

#include "common/proto/config.pb.h"

namespace airdrop {

struct ReplayServiceOptions {
  int domain = 0;
  std::string qos_file;
  std::string out_dir;
  double drain_idle_s = 1.0;    // after stop: quiet time that ends the drain
  double drain_max_s = 20.0;    // after stop: longest drain
};

int RunReplayService(const config::RunConfig& cfg, const ReplayServiceOptions& options);

}  // namespace airdrop
