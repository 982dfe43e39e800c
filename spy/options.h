// airdrop-spy's command line: what it watches (domain, run or partitions,
// topics), how it prints, and when it stops. The flags are
// common/runtime/cli.h's FlagParser's; those the spy shares with the
// cluster's processes (--domain, --run-id, --secure, --security-dir, --qos,
// --transport, --discovery-server, --peers) are registered by cli's shared
// functions, with the spy's own help where they mean more (a required
// domain, a run id that narrows what is watched).
//
// Partitions: without --run-id or --partition the spy joins {"*", ""}: "*"
// matches every named partition (every run), and "" is needed as well
// because Fast DDS 2.9 matches a writer of the default partition (no
// partition at all) only with a reader that lists the empty partition
// literally; "*" alone does not match it (seen by experiment, and so is
// EDP::valid_matching's code). --run-id ID joins the one partition of run ID
// (and announces ID, role "monitor", in the discovery data); --partition P
// (repeatable) joins the given names or fnmatch patterns instead.
//
// --secure: DDS Security with the "monitor" identity of a folder made by
// deploy/security/make_security.sh (--security-dir, default
// DefaultSecurityDir()). A missing file is reported by CheckSecurityFiles
// before any DDS entity exists.
//
// Thread-safety: none; used by main() before any thread starts.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/status.h"
#include "common/dds/topics.h"
#include "common/runtime/cli.h"
#include "common/runtime/network_options.h"
#include "spy/format.h"

namespace airdrop::dds::spy {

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
};

// The partitions joined without --run-id or --partition: every run ("*")
// and writers of the default partition ("", see above).
inline const std::vector<std::string> kDefaultPartitions{"*", ""};

// The identity the spy uses with --secure.
inline constexpr std::string_view kSpyRole = "monitor";

// Every flag of the spy on one FlagParser, writing into options().
class SpyFlags {
 public:
  SpyFlags();
  SpyFlags(const SpyFlags&) = delete;
  SpyFlags& operator=(const SpyFlags&) = delete;

  // Parses argv (argv[0] is the program name) and, unless it asks only for
  // the help or the version, checks the flags together and fills in the
  // defaults (partitions, topics, security folder). An error names the
  // offending flag, value or topic.
  StatusOr<cli::FlagParser::Request> Parse(int argc, const char* const* argv);
  const SpyOptions& options() const { return options_; }
  const cli::FlagParser& parser() const { return parser_; }

 private:
  Status Finish();

  SpyOptions options_;
  cli::FlagParser parser_;
  std::vector<std::string> partitions_;  // --partition values, in order, once each
  bool partition_given_ = false;
  bool topics_given_ = false;
};

// The --help text.
std::string Usage();

// SpyFlags::Parse's options, with help or version set when argv asks only
// for that.
StatusOr<SpyOptions> ParseArgs(int argc, const char* const* argv);

// With options.secure, checks that options.security_dir holds every file of
// the "monitor" identity; the error names the missing or unreadable file.
// Ok without --secure.
Status CheckSecurityFiles(const SpyOptions& options);

}  // namespace airdrop::dds::spy
