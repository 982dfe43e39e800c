// airdrop-spy: subscribes to airdrop topics on a domain and prints every
// sample received, one line each (spy/format.h), until stopped,
// a sample count or a duration is reached. It reads all of kAllTopics,
// including the replay's flow-control acknowledgements (airdrop/acks).
//
// Every run's endpoints live in partition "airdrop.<run_id>"
// (common/dds/participant.h RunPartition); which partitions the spy joins,
// and its other options, are spy/options.h's. With --secure, the "monitor"
// identity's permissions let it read every airdrop/* topic in any partition
// and write nothing.
//
// It never slows the system it watches: lossless topics (profiles "lossless"
// and "transitions"), episodes and acks are read with the BEST_EFFORT
// "monitor" profile (no acknowledgements, so no back-pressure and no effect
// on a reliable writer's history); weights and control use "latest_state"
// (the newest sample arrives even if published before the spy started);
// status uses "status".
//
// --statistics: instead of the samples (or as well, when topics are named),
// reads Fast DDS's statistics topics (_fastdds_statistics_*, published by
// every process run with --statistics) and prints a summary per DDS entity
// every --stats-period seconds and when it stops (spy/statistics.h):
// data sent, re-sent (loss), heartbeats, gaps, acknacks, throughput,
// latencies and lost datagrams, named by GUID, process and topic. The
// statistics readers are best-effort in the default partition (where Fast
// DDS's statistics writers are), whatever --run-id or --partition say; with
// --run-id only that run's participants are listed.
//
// Thread-safety: Spy::Stop() may be called from any thread while Run() runs
// on another; nothing else is concurrent.
#pragma once

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <vector>

#include "spy/options.h"

namespace eprosima::fastdds::dds {
class GuardCondition;
}  // namespace eprosima::fastdds::dds

namespace airdrop::dds {
class Participant;
}  // namespace airdrop::dds

namespace airdrop::dds::spy {

class StatisticsMonitor;

class Spy {
 public:
  // Joins options.domain_id in options.partitions (as process "airdrop-spy",
  // role "monitor", run options.run_id; secure if options.secure) and
  // subscribes to options.topics. `out` receives the lines and must outlive
  // the Spy. The status reader is created last, so a status writer that
  // matches the spy knows every reader exists. Throws std::runtime_error if
  // a DDS entity cannot be created (including missing or invalid security
  // files).
  Spy(const SpyOptions& options, std::ostream& out);
  ~Spy();

  Spy(const Spy&) = delete;
  Spy& operator=(const Spy&) = delete;

  // Prints samples until Stop(), options.count samples or options.duration_s
  // seconds, whichever comes first. Returns the number of samples printed.
  // With options.statistics, also prints a statistics summary every
  // options.stats_period_s and a final one before returning.
  std::uint64_t Run();

  // Makes Run() return soon (at once if it is waiting). Idempotent.
  void Stop();

  class Tap;  // one topic's reader and formatter (spy.cc)

 private:
  SpyOptions options_;
  std::ostream& out_;
  std::atomic<bool> stop_requested_{false};
  std::unique_ptr<eprosima::fastdds::dds::GuardCondition> stop_condition_;
  std::unique_ptr<Participant> participant_;
  std::vector<std::unique_ptr<Tap>> taps_;         // destroyed before participant_
  std::unique_ptr<StatisticsMonitor> statistics_;  // with options.statistics; likewise
};

}  // namespace airdrop::dds::spy
