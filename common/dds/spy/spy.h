// airdrop-spy: subscribes to airdrop topics on a domain and prints every
// sample received, one line each (common/dds/spy/format.h), until stopped,
// a sample count or a duration is reached.
//
// It never slows the system it watches: lossless topics (profiles "lossless"
// and "transitions") are read with the BEST_EFFORT "monitor" profile (no
// acknowledgements, so no back-pressure);
// weights and control use "latest_state" (the newest sample arrives even if
// published before the spy started); status uses "status".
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
#include <vector>

#include "common/dds/spy/format.h"
#include "common/dds/topics.h"
#include "common/status.h"

namespace eprosima::fastdds::dds {
class GuardCondition;
}  // namespace eprosima::fastdds::dds

namespace airdrop::dds {
class Participant;
}  // namespace airdrop::dds

namespace airdrop::dds::spy {

struct SpyOptions {
  int domain_id = -1;
  Format format = Format::kText;
  std::optional<std::uint64_t> count;    // stop after this many samples in total
  std::optional<double> duration_s;      // stop after this many seconds
  std::vector<const TopicSpec*> topics;  // default: all of kAllTopics
  std::string qos_file;                  // empty: ResolveQosFile's default
  bool help = false;                     // --help given: print Usage(), run nothing
};

// The --help text.
std::string Usage();

// Parses argv (argv[0] is the program name). An error names the offending
// flag, value or topic.
StatusOr<SpyOptions> ParseArgs(int argc, const char* const* argv);

class Spy {
 public:
  // Joins options.domain_id and subscribes to options.topics. `out` receives
  // the lines and must outlive the Spy. Throws std::runtime_error if a DDS
  // entity cannot be created.
  Spy(const SpyOptions& options, std::ostream& out);
  ~Spy();

  Spy(const Spy&) = delete;
  Spy& operator=(const Spy&) = delete;

  // Prints samples until Stop(), options.count samples or options.duration_s
  // seconds, whichever comes first. Returns the number of samples printed.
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
  std::vector<std::unique_ptr<Tap>> taps_;  // destroyed before participant_
};

}  // namespace airdrop::dds::spy
