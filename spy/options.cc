#include "spy/options.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/base/parse.h"
#include "common/dds/participant.h"
#include "common/dds/security.h"

namespace airdrop::dds::spy {

namespace {

std::string KnownTopics() {
  std::string known;
  for (const TopicSpec& topic : kAllTopics) {
    known += (known.empty() ? "" : ", ") + std::string(topic.short_name);
  }
  return known;
}

// A number of seconds in (0, max].
Status ParseSeconds(const std::string& text, double max, const char* want, double* seconds) {
  const std::optional<double> value = ParseNumber<double>(text);
  if (!value || !std::isfinite(*value) || *value <= 0 || *value > max) {
    return Status::Error(want);
  }
  *seconds = *value;
  return Status::Ok();
}

}  // namespace

SpyFlags::SpyFlags()
    : parser_("airdrop-spy",
              "Prints every sample received on the airdrop topics of DDS domain D, one line "
              "each;\nwith --statistics, a summary of Fast DDS's statistics per DDS entity "
              "instead.") {
  parser_.SetSynopsis(
      "--domain D [--run-id ID | --partition P ...] [--secure]\n"
      "                   [--security-dir DIR] [--json] [--count N] [--duration SEC]\n"
      "                   [--statistics [--stats-period SEC]]\n"
      "                   [--qos FILE] [--transport shm+udp|udp]\n"
      "                   [--discovery-server HOST:PORT] [--peers HOST,...] [topic ...]");
  cli::RegisterDomainFlag(&parser_, &options_.domain_id);
  parser_.SetHelp("domain", "DDS domain id (0.." + std::to_string(kMaxDomainId) + "), required");
  cli::RegisterRunIdFlag(&parser_, &options_.run_id);
  parser_.SetHelp("run-id",
                  "watch run ID only (partition airdrop.ID); default: every run\n"
                  "and unpartitioned writers (partitions \"*\" and \"\")");
  parser_.AddValue(
      "partition", "P",
      "join partition P instead (a name or fnmatch pattern, \"\" is\n"
      "the default partition); repeatable; not with --run-id",
      [this](const std::string& v) {
        if (std::find(partitions_.begin(), partitions_.end(), v) == partitions_.end()) {
          partitions_.push_back(v);
        }
        partition_given_ = true;
        return Status::Ok();
      });
  cli::RegisterSecurityFlags(&parser_, &options_.secure, &options_.security_dir);
  parser_.SetHelp("secure", "DDS Security with the \"monitor\" identity (see --security-dir)");
  parser_.SetHelp("security-dir",
                  "folder made by deploy/security/make_security.sh; implies\n"
                  "--secure (default: $AIRDROP_SECURITY_DIR, else\n" +
                      DefaultSecurityDir() + ")");
  parser_.AddSwitch("json",
                    "one JSON object per line (with a \"topic\" field; statistics\n"
                    "lines have a \"stats\" field) instead of text",
                    [this] { options_.format = Format::kJson; });
  parser_.AddValue("count", "N", "exit after N samples in total", [this](const std::string& v) {
    const std::optional<std::uint64_t> count = ParseNumber<std::uint64_t>(v);
    if (!count || *count == 0) return Status::Error("want an integer >= 1");
    options_.count = *count;
    return Status::Ok();
  });
  parser_.AddValue("duration", "SEC", "exit after SEC seconds", [this](const std::string& v) {
    double seconds = 0;
    if (Status s = ParseSeconds(v, HUGE_VAL, "want a number of seconds > 0", &seconds); !s.ok()) {
      return s;
    }
    options_.duration_s = seconds;
    return Status::Ok();
  });
  parser_.AddSwitch("statistics",
                    "read Fast DDS's statistics topics (_fastdds_statistics_*, sent\n"
                    "by processes run with --statistics) and print, every\n"
                    "--stats-period and at exit, one line per writer (data sent,\n"
                    "resent = loss on a link, heartbeats, gaps, throughput), reader\n"
                    "(acknacks, nackfrags, throughput), participant (host, pid),\n"
                    "writer->reader latency and lossy network path, named by GUID,\n"
                    "process and topic. Samples are printed only for the topics\n"
                    "named; --count needs one. With --run-id: that run only",
                    [this] { options_.statistics = true; });
  parser_.AddValue("stats-period", "SEC",
                   "seconds between two statistics summaries (default 5);\nimplies --statistics",
                   [this](const std::string& v) {
                     if (Status s = ParseSeconds(v, 86400, "want a number of seconds in (0, 86400]",
                                                 &options_.stats_period_s);
                         !s.ok()) {
                       return s;
                     }
                     options_.statistics = true;
                     return Status::Ok();
                   });
  cli::RegisterQosFlag(&parser_, &options_.qos_file);
  cli::RegisterTransportFlags(&parser_, &options_.network);
  parser_.SetHelp("transport", "shm+udp (default) or udp");
  parser_.SetHelp("discovery-server",
                  "discover through this Fast DDS discovery server (as a\n"
                  "SUPER_CLIENT: every participant) instead of multicast");
  parser_.SetHelp("peers", "unicast discovery to these hosts (HOST or HOST:PORT)");
  parser_.AllowPositional(
      "topic",
      "the topics to print (default: all): " + KnownTopics() +
          "\nArrays are summarised as their length and first " + std::to_string(kPreviewValues) +
          " values. Lossless topics are read\n"
          "best-effort, so the spy never slows the writers (it may miss samples under load).\n"
          "SIGINT/SIGTERM stop it. Exit status: 0 done, 1 DDS failure, 2 bad arguments or\n"
          "missing security files.",
      [this](const std::string& name) {
        topics_given_ = true;
        const TopicSpec* topic = FindTopic(name);
        if (topic == nullptr) {
          return Status::Error("unknown topic '" + name + "' (known: " + KnownTopics() + ")");
        }
        if (std::find(options_.topics.begin(), options_.topics.end(), topic) ==
            options_.topics.end()) {
          options_.topics.push_back(topic);
        }
        return Status::Ok();
      });
}

StatusOr<cli::FlagParser::Request> SpyFlags::Parse(int argc, const char* const* argv) {
  const StatusOr<cli::FlagParser::Request> request = parser_.ParseArgs(argc, argv);
  if (!request.ok() || *request != cli::FlagParser::Request::kRun) {
    return request;
  }
  if (Status s = Finish(); !s.ok()) {
    return s;
  }
  return request;
}

Status SpyFlags::Finish() {
  if (options_.domain_id < 0) {
    return Status::Error("missing required flag '--domain' (see --help)");
  }
  if (partition_given_ && !options_.run_id.empty()) {
    return Status::Error(
        "flags '--run-id' and '--partition' exclude each other (--run-id ID is --partition " +
        RunPartition(options_.run_id) + ")");
  }
  if (!options_.run_id.empty()) {
    options_.partitions = {RunPartition(options_.run_id)};
  } else if (partition_given_) {
    options_.partitions = partitions_;
  } else {
    options_.partitions = kDefaultPartitions;
  }
  if (options_.secure && options_.security_dir.empty()) {
    options_.security_dir = DefaultSecurityDir();
  }
  if (options_.statistics && !topics_given_ && options_.count) {
    return Status::Error(
        "flag '--count' counts samples, and with '--statistics' none are printed unless topics "
        "are named (use --duration, or name the topics)");
  }
  if (options_.topics.empty() && !options_.statistics) {
    for (const TopicSpec& topic : kAllTopics) {
      options_.topics.push_back(&topic);
    }
  }
  return Status::Ok();
}

std::string Usage() { return SpyFlags().parser().Usage(); }

StatusOr<SpyOptions> ParseArgs(int argc, const char* const* argv) {
  SpyFlags flags;
  const StatusOr<cli::FlagParser::Request> request = flags.Parse(argc, argv);
  if (!request.ok()) {
    return request.status();
  }
  SpyOptions options = flags.options();
  options.help = *request == cli::FlagParser::Request::kHelp;
  options.version = *request == cli::FlagParser::Request::kVersion;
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

}  // namespace airdrop::dds::spy
