#include "spy/spy.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "common/dds/internal.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "common/dds/security.h"
#include "common/runtime/cli.h"
#include "spy/statistics.h"

namespace airdrop::dds::spy {

namespace fdds = eprosima::fastdds::dds;

// Type-erased view of one subscribed topic.
class Spy::Tap {
 public:
  virtual ~Tap() = default;
  virtual fdds::Condition& condition() = 0;
  // Formats and writes up to `max` waiting samples to `out`; returns how many.
  virtual std::uint64_t Drain(std::uint64_t max, Format format, std::ostream& out) = 0;
};

namespace {

template <typename T, typename PubSubType>
class TypedTap final : public Spy::Tap {
 public:
  TypedTap(Participant& participant, const TopicSpec& topic)
      : short_name_(topic.short_name), reader_(participant, topic.name, ReaderProfile(topic)) {}

  fdds::Condition& condition() override { return reader_.data_condition(); }

  std::uint64_t Drain(std::uint64_t max, Format format, std::ostream& out) override {
    std::uint64_t printed = 0;
    while (printed < max && reader_.TakeNext(sample_)) {
      out << FormatSample(short_name_, sample_, format) << '\n';
      ++printed;
    }
    return printed;
  }

 private:
  // A tool must never acknowledge a lossless stream: a slow or stopped spy
  // would otherwise hold back the writers (see spy.h). Only the latest-state
  // and status profiles are safe to share; everything else (lossless
  // streams, episodes, acks) is watched with the best-effort monitor profile.
  static std::string_view ReaderProfile(const TopicSpec& topic) {
    if (topic.profile == kLatestStateProfile || topic.profile == kStatusProfile) {
      return topic.profile;
    }
    return kMonitorProfile;
  }

  std::string_view short_name_;
  Reader<T, PubSubType> reader_;
  T sample_;  // reused: its sequences keep their capacity
};

std::unique_ptr<Spy::Tap> MakeTap(Participant& participant, const TopicSpec& topic) {
  const std::string_view name = topic.short_name;
  if (name == kTransitions.short_name) {
    return std::make_unique<TypedTap<msg::TransitionBatch, msg::TransitionBatchPubSubType>>(
        participant, topic);
  }
  if (name == kSampleRequests.short_name) {
    return std::make_unique<TypedTap<msg::SampleRequest, msg::SampleRequestPubSubType>>(participant,
                                                                                        topic);
  }
  if (name == kSampleBatches.short_name) {
    return std::make_unique<TypedTap<msg::SampleBatch, msg::SampleBatchPubSubType>>(participant,
                                                                                    topic);
  }
  if (name == kPriorityUpdates.short_name) {
    return std::make_unique<TypedTap<msg::PriorityUpdate, msg::PriorityUpdatePubSubType>>(
        participant, topic);
  }
  if (name == kWeights.short_name) {
    return std::make_unique<TypedTap<msg::ActorWeights, msg::ActorWeightsPubSubType>>(participant,
                                                                                      topic);
  }
  if (name == kEpisodes.short_name) {
    return std::make_unique<TypedTap<msg::EpisodeResult, msg::EpisodeResultPubSubType>>(participant,
                                                                                        topic);
  }
  if (name == kControl.short_name) {
    return std::make_unique<TypedTap<msg::Control, msg::ControlPubSubType>>(participant, topic);
  }
  if (name == kStatus.short_name) {
    return std::make_unique<TypedTap<msg::ProcessStatus, msg::ProcessStatusPubSubType>>(participant,
                                                                                        topic);
  }
  if (name == kAcks.short_name) {
    return std::make_unique<TypedTap<msg::StreamAck, msg::StreamAckPubSubType>>(participant, topic);
  }
  AIRDROP_CHECK(false && "topic missing from MakeTap");
  return nullptr;
}

template <typename Number>
bool ParseNumber(std::string_view text, Number& value) {
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, value);
  return error == std::errc() && ptr == end && !text.empty();
}

std::string KnownTopics() {
  std::string known;
  for (const TopicSpec& topic : kAllTopics) {
    known += (known.empty() ? "" : ", ") + std::string(topic.short_name);
  }
  return known;
}

}  // namespace

std::string Usage() {
  return "usage: airdrop-spy --domain D [--run-id ID | --partition P ...] [--secure]\n"
         "                   [--security-dir DIR] [--json] [--count N] [--duration SEC]\n"
         "                   [--statistics [--stats-period SEC]]\n"
         "                   [--qos FILE] [--transport shm+udp|udp]\n"
         "                   [--discovery-server HOST:PORT] [--peers HOST,...] [topic ...]\n"
         "\n"
         "Prints every sample received on the airdrop topics of DDS domain D, one line each;\n"
         "with --statistics, a summary of Fast DDS's statistics per DDS entity instead.\n"
         "\n"
         "  --domain D          DDS domain id (0.." +
         std::to_string(kMaxDomainId) +
         "), required\n"
         "  --run-id ID         watch run ID only (partition airdrop.ID); default: every run\n"
         "                      and unpartitioned writers (partitions \"*\" and \"\")\n"
         "  --partition P       join partition P instead (a name or fnmatch pattern, \"\" is\n"
         "                      the default partition); repeatable; not with --run-id\n"
         "  --secure            DDS Security with the \"monitor\" identity (see --security-dir)\n"
         "  --security-dir DIR  folder made by deploy/security/make_security.sh; implies\n"
         "                      --secure (default: $AIRDROP_SECURITY_DIR, else\n"
         "                      " +
         DefaultSecurityDir() +
         ")\n"
         "  --json              one JSON object per line (with a \"topic\" field; statistics\n"
         "                      lines have a \"stats\" field) instead of text\n"
         "  --count N           exit after N samples in total\n"
         "  --duration SEC      exit after SEC seconds\n"
         "  --statistics        read Fast DDS's statistics topics (_fastdds_statistics_*, sent\n"
         "                      by processes run with --statistics) and print, every\n"
         "                      --stats-period and at exit, one line per writer (data sent,\n"
         "                      resent = loss on a link, heartbeats, gaps, throughput), reader\n"
         "                      (acknacks, nackfrags, throughput), participant (host, pid),\n"
         "                      writer->reader latency and lossy network path, named by GUID,\n"
         "                      process and topic. Samples are printed only for the topics\n"
         "                      named; --count needs one. With --run-id: that run only\n"
         "  --stats-period SEC  seconds between two statistics summaries (default 5);\n"
         "                      implies --statistics\n"
         "  --qos FILE          Fast DDS XML profiles (default: FASTRTPS_DEFAULT_PROFILES_FILE,\n"
         "                      else the installed or source-tree deploy/qos/airdrop_qos.xml)\n"
         "  --transport KIND    shm+udp (default) or udp\n"
         "  --discovery-server HOST:PORT\n"
         "                      discover through this Fast DDS discovery server (as a\n"
         "                      SUPER_CLIENT: every participant) instead of multicast\n"
         "  --peers HOST,...    unicast discovery to these hosts (HOST or HOST:PORT)\n"
         "  --log-level LEVEL   trace, debug, info (default), warn, error or off\n"
         "  --version           print the version and exit\n"
         "  --help              this text\n"
         "\n"
         "topics (default: all): " +
         KnownTopics() +
         "\n"
         "Arrays are summarised as their length and first " +
         std::to_string(kPreviewValues) +
         " values. Lossless topics are read\n"
         "best-effort, so the spy never slows the writers (it may miss samples under load).\n"
         "SIGINT/SIGTERM stop it. Exit status: 0 done, 1 DDS failure, 2 bad arguments or\n"
         "missing security files.\n";
}

StatusOr<SpyOptions> ParseArgs(int argc, const char* const* argv) {
  SpyOptions options;
  bool domain_given = false;
  bool partition_given = false;
  bool topics_given = false;
  std::vector<std::string> partitions;  // --partition values, in order, once each
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg.size() < 2 || arg.substr(0, 2) != "--") {
      if (!arg.empty() && arg[0] == '-') {
        return Status::Error("unknown flag '" + std::string(arg) + "' (see --help)");
      }
      topics_given = true;
      const TopicSpec* topic = FindTopic(arg);
      if (topic == nullptr) {
        return Status::Error("unknown topic '" + std::string(arg) + "' (known: " + KnownTopics() +
                             ")");
      }
      if (std::find(options.topics.begin(), options.topics.end(), topic) == options.topics.end()) {
        options.topics.push_back(topic);
      }
      continue;
    }
    // --flag=value or --flag value.
    std::string_view flag = arg;
    std::optional<std::string_view> inline_value;
    if (const auto eq = arg.find('='); eq != std::string_view::npos) {
      flag = arg.substr(0, eq);
      inline_value = arg.substr(eq + 1);
    }
    const auto takes_value = [&](std::string_view& value) -> Status {
      if (inline_value) {
        value = *inline_value;
        return Status::Ok();
      }
      if (i + 1 >= argc) {
        return Status::Error("flag '" + std::string(flag) + "' needs a value");
      }
      value = argv[++i];
      return Status::Ok();
    };
    const auto no_value = [&]() -> Status {
      return inline_value ? Status::Error("flag '" + std::string(flag) + "' takes no value")
                          : Status::Ok();
    };
    std::string_view value;
    if (flag == "--help") {
      options.help = true;
    } else if (flag == "--version") {
      options.version = true;
    } else if (flag == "--log-level") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      auto level = cli::ParseLogLevel(std::string(value));
      if (!level.ok()) {
        return Status::Error("bad --log-level: " + level.status().message());
      }
      options.log_level = *level;
    } else if (flag == "--json") {
      if (Status s = no_value(); !s.ok()) {
        return s;
      }
      options.format = Format::kJson;
    } else if (flag == "--domain") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      if (!ParseNumber(value, options.domain_id) || options.domain_id < 0 ||
          options.domain_id > kMaxDomainId) {
        return Status::Error("bad --domain '" + std::string(value) + "': want an integer 0.." +
                             std::to_string(kMaxDomainId));
      }
      domain_given = true;
    } else if (flag == "--count") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      std::uint64_t count = 0;
      if (!ParseNumber(value, count) || count == 0) {
        return Status::Error("bad --count '" + std::string(value) + "': want an integer >= 1");
      }
      options.count = count;
    } else if (flag == "--duration") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      double seconds = 0;
      if (!ParseNumber(value, seconds) || !std::isfinite(seconds) || seconds <= 0) {
        return Status::Error("bad --duration '" + std::string(value) +
                             "': want a number of seconds > 0");
      }
      options.duration_s = seconds;
    } else if (flag == "--statistics") {
      if (Status s = no_value(); !s.ok()) {
        return s;
      }
      options.statistics = true;
    } else if (flag == "--stats-period") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      double seconds = 0;
      if (!ParseNumber(value, seconds) || !std::isfinite(seconds) || seconds <= 0 ||
          seconds > 86400) {
        return Status::Error("bad --stats-period '" + std::string(value) +
                             "': want a number of seconds in (0, 86400]");
      }
      options.stats_period_s = seconds;
      options.statistics = true;
    } else if (flag == "--qos") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      options.qos_file = std::string(value);
    } else if (flag == "--run-id") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      const std::string run_id(value);
      if (run_id.empty()) {
        return Status::Error("bad --run-id '': want 1..64 characters of [A-Za-z0-9_.-]");
      }
      if (const std::string error = RunIdError(run_id); !error.empty()) {
        return Status::Error("bad --run-id: " + error);
      }
      options.run_id = run_id;
    } else if (flag == "--partition") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      const std::string partition(value);
      if (std::find(partitions.begin(), partitions.end(), partition) == partitions.end()) {
        partitions.push_back(partition);
      }
      partition_given = true;
    } else if (flag == "--secure") {
      if (Status s = no_value(); !s.ok()) {
        return s;
      }
      options.secure = true;
    } else if (flag == "--security-dir") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      if (value.empty()) {
        return Status::Error("bad --security-dir '': want a folder");
      }
      options.security_dir = std::string(value);
      options.secure = true;
    } else if (flag == "--transport") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      auto transport = ParseTransport(std::string(value));
      if (!transport.ok()) {
        return Status::Error("bad --transport: " + transport.status().message());
      }
      options.network.transport = *transport;
    } else if (flag == "--discovery-server") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      auto server = ParseHostPort(std::string(value));
      if (!server.ok()) {
        return Status::Error("bad --discovery-server: " + server.status().message());
      }
      options.network.discovery_server = std::string(value);
    } else if (flag == "--peers") {
      if (Status s = takes_value(value); !s.ok()) {
        return s;
      }
      auto peers = ParsePeers(std::string(value));
      if (!peers.ok()) {
        return Status::Error("bad --peers: " + peers.status().message());
      }
      options.network.peers.push_back(std::string(value));
    } else {
      return Status::Error("unknown flag '" + std::string(flag) + "' (see --help)");
    }
  }
  if (options.help || options.version) {
    return options;
  }
  if (!domain_given) {
    return Status::Error("missing required flag '--domain' (see --help)");
  }
  if (partition_given && !options.run_id.empty()) {
    return Status::Error(
        "flags '--run-id' and '--partition' exclude each other (--run-id ID is --partition " +
        RunPartition(options.run_id) + ")");
  }
  if (!options.run_id.empty()) {
    options.partitions = {RunPartition(options.run_id)};
  } else if (partition_given) {
    options.partitions = std::move(partitions);
  } else {
    options.partitions = kDefaultPartitions;
  }
  if (options.secure && options.security_dir.empty()) {
    options.security_dir = DefaultSecurityDir();
  }
  if (options.statistics && !topics_given && options.count) {
    return Status::Error(
        "flag '--count' counts samples, and with '--statistics' none are printed unless topics "
        "are named (use --duration, or name the topics)");
  }
  if (options.topics.empty() && !options.statistics) {
    for (const TopicSpec& topic : kAllTopics) {
      options.topics.push_back(&topic);
    }
  }
  return options;
}

Status CheckSecurityFiles(const SpyOptions& options) {
  if (!options.secure) {
    return Status::Ok();
  }
  try {
    (void)ResolveSecurityFiles(options.security_dir, std::string(kSpyRole));
  } catch (const std::runtime_error& error) {
    return Status::Error(error.what());
  }
  return Status::Ok();
}

Spy::Spy(const SpyOptions& options, std::ostream& out)
    : options_(options), out_(out), stop_condition_(std::make_unique<fdds::GuardCondition>()) {
  ParticipantOptions participant_options;
  participant_options.qos_file = options_.qos_file;
  participant_options.run_id = options_.run_id;
  participant_options.role = std::string(kSpyRole);
  // One name per spy process: two spies on a run are not impostors of each other.
  participant_options.process = "airdrop-spy-" + std::to_string(::getpid());
  // Always explicit: an empty list would mean "the default partition only".
  if (!options_.partitions.empty()) {
    participant_options.partitions = options_.partitions;
  } else if (!options_.run_id.empty()) {
    participant_options.partitions = {RunPartition(options_.run_id)};
  } else {
    participant_options.partitions = kDefaultPartitions;
  }
  if (options_.secure) {
    participant_options.security_dir =
        options_.security_dir.empty() ? DefaultSecurityDir() : options_.security_dir;
  }
  participant_options.network = options_.network;
  if (options_.statistics) {
    // The spy's own participant must not publish statistics: Fast DDS would
    // register its own C++ types under the names the spy's readers use.
    participant_options.network.statistics = false;
    ::unsetenv("FASTDDS_STATISTICS");
  }
  participant_ =
      std::make_unique<Participant>(options_.domain_id, "airdrop-spy", participant_options);
  if (options_.statistics) {
    // With --run-id, only the run's participants are reported.
    statistics_ = std::make_unique<StatisticsMonitor>(*participant_, options_.run_id);
  }
  // Status last: once a status writer matches the spy, all its readers
  // exist (tests wait for that).
  std::vector<const TopicSpec*> topics = options_.topics;
  std::stable_partition(topics.begin(), topics.end(), [](const TopicSpec* topic) {
    return topic->short_name != kStatus.short_name;
  });
  for (const TopicSpec* topic : topics) {
    taps_.push_back(MakeTap(*participant_, *topic));
  }
}

Spy::~Spy() = default;

std::uint64_t Spy::Run() {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const Clock::time_point deadline =
      options_.duration_s ? start + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(*options_.duration_s))
                          : Clock::time_point::max();
  const std::uint64_t limit = options_.count.value_or(std::numeric_limits<std::uint64_t>::max());
  // Statistics are taken every kStatisticsPoll (their readers keep the
  // newest samples of each entity meanwhile) and summarised every period.
  constexpr std::chrono::milliseconds kStatisticsPoll(200);
  const Clock::duration period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.stats_period_s));
  Clock::time_point next_poll = start + kStatisticsPoll;
  Clock::time_point next_report = start + period;
  const auto report = [&](bool final) {
    statistics_->Poll();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    for (const std::string& line : statistics_->Report(options_.format, elapsed, final)) {
      out_ << line << '\n';
    }
    out_.flush();
  };

  // Local to Run(): destroyed, detaching every condition, before the readers are.
  fdds::WaitSet wait_set;
  wait_set.attach_condition(*stop_condition_);
  for (const auto& tap : taps_) {
    wait_set.attach_condition(tap->condition());
  }

  std::uint64_t printed = 0;
  while (printed < limit && !stop_requested_.load(std::memory_order_acquire)) {
    const Clock::time_point now = Clock::now();
    if (now >= deadline) {
      break;
    }
    const Clock::time_point wake = statistics_ ? std::min(deadline, next_poll) : deadline;
    fdds::ConditionSeq active;
    // A far-away deadline saturates in ToDuration.
    wait_set.wait(active, wake == Clock::time_point::max()
                              ? internal::ToDuration(std::chrono::hours(24))
                              : internal::ToDuration(wake - now));
    for (const auto& tap : taps_) {
      if (printed >= limit) {
        break;
      }
      printed += tap->Drain(limit - printed, options_.format, out_);
    }
    out_.flush();
    if (statistics_ && Clock::now() >= next_poll) {
      statistics_->Poll();
      next_poll = Clock::now() + kStatisticsPoll;
      if (Clock::now() >= next_report && Clock::now() < deadline) {
        report(false);
        while (next_report <= Clock::now()) {
          next_report += period;
        }
      }
    }
  }
  if (statistics_) {
    report(true);
  }
  return printed;
}

void Spy::Stop() {
  stop_requested_.store(true, std::memory_order_release);
  stop_condition_->set_trigger_value(true);
}

}  // namespace airdrop::dds::spy
