// airdrop-spy: subscribes to airdrop topics on a domain and prints every
// sample received, one line each (spy/format.h), until stopped,
// a sample count or a duration is reached. It reads all of kAllTopics,
// including the replay's flow-control acknowledgements (airdrop/acks).
//
// Partitions: every run's endpoints live in partition "airdrop.<run_id>"
// (common/dds/participant.h RunPartition). By default the spy joins
// {"*", ""}: "*" matches every named partition (every run), and "" is needed
// as well because Fast DDS 2.9 matches a writer of the default partition (no
// partition at all) only with a reader that lists the empty partition
// literally; "*" alone does not match it (seen by experiment, and so is
// EDP::valid_matching's code). --run-id ID joins the one partition of run ID
// (and announces ID, role "monitor", in the discovery data); --partition P
// (repeatable) joins the given names or fnmatch patterns instead.
//
// --secure: DDS Security with the "monitor" identity of a folder made by
// deploy/security/make_security.sh (--security-dir, default
// DefaultSecurityDir()); its permissions let it read every airdrop/* topic in
// any partition and write nothing. A missing file is reported by
// CheckSecurityFiles before any DDS entity exists.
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
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/status.h"
#include "common/dds/topics.h"
#include "common/runtime/network_options.h"
#include "spy/format.h"

namespace eprosima::fastdds::dds {
class GuardCondition;
}  // namespace eprosima::fastdds::dds

namespace airdrop::dds {
class Participant;
}  // namespace airdrop::dds

namespace airdrop::dds::spy {

class StatisticsMonitor;

struct SpyOptions {
  int domain_id = -1;
  Format format = Format::kText;
  std::optional<std::uint64_t> count;  // stop after this many samples in total
  std::optional<double> duration_s;    // stop after this many seconds
  // Default: all of kAllTopics; with --statistics, none unless named.
  std::vector<const TopicSpec*> topics;
  std::string qos_file;  // empty: ResolveQosFile's default
  std::string run_id;    // --run-id: announced, and its partition joined
  // The partitions joined, always explicit after ParseArgs: RunPartition(run_id)
  // with --run-id, the --partition values, else kDefaultPartitions.
  std::vector<std::string> partitions;
  bool secure = false;       // --secure or --security-dir
  std::string security_dir;  // with secure: the folder (default DefaultSecurityDir())
  // --transport, --discovery-server (joined as a SUPER_CLIENT), --peers.
  NetworkOptions network = [] {
    NetworkOptions n;
    n.monitor = true;
    return n;
  }();
  bool statistics = false;      // --statistics: summarise Fast DDS's statistics topics
  double stats_period_s = 5.0;  // --stats-period: seconds between two summaries
  bool help = false;            // --help given: print Usage(), run nothing
  bool version = false;         // --version given: print it, run nothing
  int log_level = -1;           // --log-level as spdlog's level; -1: the default
};

// The partitions joined without --run-id or --partition: every run ("*")
// and writers of the default partition ("", see above).
inline const std::vector<std::string> kDefaultPartitions{"*", ""};

// The identity the spy uses with --secure.
inline constexpr std::string_view kSpyRole = "monitor";

// The --help text.
std::string Usage();

// Parses argv (argv[0] is the program name). An error names the offending
// flag, value or topic.
StatusOr<SpyOptions> ParseArgs(int argc, const char* const* argv);

// With options.secure, checks that options.security_dir holds every file of
// the "monitor" identity; the error names the missing or unreadable file.
// Ok without --secure.
Status CheckSecurityFiles(const SpyOptions& options);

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
