#include "common/runtime/cli.h"

#include <google/protobuf/text_format.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "common/config/config.h"

#ifndef AIRDROP_VERSION
#error "AIRDROP_VERSION must be defined by the build (common/CMakeLists.txt)"
#endif

namespace airdrop::cli {

const char* Version() { return AIRDROP_VERSION; }

StatusOr<int> ParseLogLevel(const std::string& text) {
  for (const auto& [name, level] :
       std::initializer_list<std::pair<const char*, spdlog::level::level_enum>>{
           {"trace", spdlog::level::trace},
           {"debug", spdlog::level::debug},
           {"info", spdlog::level::info},
           {"warn", spdlog::level::warn},
           {"error", spdlog::level::err},
           {"off", spdlog::level::off}}) {
    if (text == name) return static_cast<int>(level);
  }
  return Status::Error("unknown log level '" + text +
                       "': expected trace, debug, info, warn, error or off");
}

FlagParser::FlagParser(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {
  AddValue("log-level", "LEVEL", "trace, debug, info (default), warn, error or off",
           [](const std::string& v) {
             auto level = ParseLogLevel(v);
             if (!level.ok()) return level.status();
             spdlog::set_level(static_cast<spdlog::level::level_enum>(*level));
             return Status::Ok();
           });
}

void FlagParser::AddValue(const std::string& name, const std::string& value_name,
                          const std::string& help,
                          std::function<Status(const std::string&)> on_value) {
  flags_[name] = {value_name, help, std::move(on_value), nullptr};
  order_.push_back(name);
}

void FlagParser::AddSwitch(const std::string& name, const std::string& help,
                           std::function<void()> on_set) {
  flags_[name] = {"", help, nullptr, std::move(on_set)};
  order_.push_back(name);
}

void FlagParser::AllowPositional(const std::string& name, const std::string& help) {
  allow_positional_ = true;
  positional_name_ = name;
  positional_help_ = help;
}

std::string FlagParser::Usage() const {
  std::string u = "usage: " + program_ + " [flags]" +
                  (allow_positional_ ? " [" + positional_name_ + " ...]" : "") + "\n" + summary_ +
                  "\n\nflags:\n";
  for (const std::string& name : order_) {
    const Flag& f = flags_.at(name);
    std::string left = "  --" + name + (f.value_name.empty() ? "" : " " + f.value_name);
    if (left.size() < 28) left.resize(28, ' ');
    u += left + " " + f.help + "\n";
  }
  u += "  --version                  print the version and exit\n";
  u += "  --help                     print this help and exit\n";
  if (allow_positional_) u += "\n" + positional_name_ + ": " + positional_help_ + "\n";
  return u;
}

bool FlagParser::Parse(int argc, char** argv, int* exit_code) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(Usage().c_str(), stdout);
      *exit_code = 0;
      return false;
    }
    if (arg == "--version") {
      std::printf("%s %s\n", program_.c_str(), Version());
      *exit_code = 0;
      return false;
    }
    if (arg.rfind("--", 0) != 0) {
      if (!allow_positional_) {
        std::fprintf(stderr, "%s: unexpected argument \"%s\" (see --help)\n", program_.c_str(),
                     arg.c_str());
        *exit_code = 2;
        return false;
      }
      positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2), value;
    bool has_value = false;
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    auto it = flags_.find(name);
    if (it == flags_.end()) {
      std::fprintf(stderr, "%s: unknown flag --%s (see --help)\n", program_.c_str(), name.c_str());
      *exit_code = 2;
      return false;
    }
    Flag& f = it->second;
    if (f.on_set) {
      if (has_value) {
        std::fprintf(stderr, "%s: flag --%s takes no value\n", program_.c_str(), name.c_str());
        *exit_code = 2;
        return false;
      }
      f.on_set();
      continue;
    }
    if (!has_value) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s: flag --%s needs a value (%s)\n", program_.c_str(), name.c_str(),
                     f.value_name.c_str());
        *exit_code = 2;
        return false;
      }
      value = argv[++i];
    }
    if (Status s = f.on_value(value); !s.ok()) {
      std::fprintf(stderr, "%s: --%s %s: %s\n", program_.c_str(), name.c_str(), value.c_str(),
                   s.message().c_str());
      *exit_code = 2;
      return false;
    }
  }
  return true;
}

StatusOr<long long> ParseInt(const std::string& text, long long min, long long max) {
  if (text.empty()) return Status::Error("empty value, expected an integer");
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (errno != 0 || end == text.c_str() || *end != '\0') return Status::Error("not an integer");
  if (v < min || v > max) {
    return Status::Error("must be in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return v;
}

StatusOr<double> ParseDouble(const std::string& text) {
  if (text.empty()) return Status::Error("empty value, expected a number");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end == text.c_str() || *end != '\0' || !std::isfinite(v)) {
    return Status::Error("not a finite number");
  }
  return v;
}

void RunFlags::Register(FlagParser* parser) {
  parser->AddValue("config", "FILE",
                   "run configuration (protobuf text format, common/proto/config.proto)",
                   [this](const std::string& v) {
                     config_file_ = v;
                     return Status::Ok();
                   });
  parser->AddValue("set", "FIELD=VALUE",
                   "override one configuration field, e.g. agent.actor_lr=3e-4 (repeatable)",
                   [this](const std::string& v) {
                     if (v.find('=') == std::string::npos) {
                       return Status::Error("expected FIELD=VALUE");
                     }
                     overrides_.push_back(v);
                     return Status::Ok();
                   });
  parser->AddValue("task", "turn_round|guidance|drop", "the task (default turn_round)",
                   [this](const std::string& v) {
                     auto t = config::ParseTask(v);
                     if (!t.ok()) return t.status();
                     task_ = *t;
                     return Status::Ok();
                   });
  parser->AddValue("seed", "S", "training seed (config: seed)", [this](const std::string& v) {
    auto n = ParseInt(v, 0, std::numeric_limits<long long>::max());
    if (!n.ok()) return n.status();
    overrides_.push_back("seed=" + v);
    return Status::Ok();
  });
  parser->AddValue("episodes", "M", "episode budget over all actors (config: schedule.episodes)",
                   [this](const std::string& v) {
                     auto n = ParseInt(v, 1, 100000000);
                     if (!n.ok()) return n.status();
                     overrides_.push_back("schedule.episodes=" + v);
                     return Status::Ok();
                   });
  parser->AddSwitch("check-config",
                    "validate the flags and the configuration, print the resolved "
                    "configuration (protobuf text format) and exit without running",
                    [this] { check_config_ = true; });
  parser->AddValue("replay", "per|uniform", "prioritised (PER) or uniform (UER) replay",
                   [this](const std::string& v) {
                     if (v == "per") {
                       overrides_.push_back("replay.prioritized=true");
                     } else if (v == "uniform" || v == "uer") {
                       overrides_.push_back("replay.prioritized=false");
                     } else {
                       return Status::Error("expected per or uniform");
                     }
                     return Status::Ok();
                   });
}

int PrintCheckedConfig(const config::RunConfig& cfg, const char* program) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(cfg, &text);
  std::fputs(text.c_str(), stdout);
  std::fprintf(stderr, "%s: configuration OK\n", program);
  return 0;
}

void ProcessFlags::Register(FlagParser* parser, const std::string& out_help) {
  parser->AddValue("domain", "D", "DDS domain id (0..232, default 0)",
                   [this](const std::string& v) {
                     auto n = ParseInt(v, 0, 232);
                     if (!n.ok()) return n.status();
                     options.domain = static_cast<int>(*n);
                     return Status::Ok();
                   });
  parser->AddValue("qos", "FILE", "Fast DDS XML QoS profiles (default deploy/qos/airdrop_qos.xml)",
                   [this](const std::string& v) {
                     options.qos_file = v;
                     return Status::Ok();
                   });
  parser->AddValue("out", "DIR", out_help, [this](const std::string& v) {
    options.out_dir = v;
    return Status::Ok();
  });
  parser->AddValue("peer-timeout", "SEC",
                   "exit non-zero when a peer it needs is missing this long (default 300)",
                   [this](const std::string& v) {
                     auto x = ParseDouble(v);
                     if (!x.ok()) return x.status();
                     if (!(*x > 0)) return Status::Error("must be > 0");
                     options.peer_timeout_s = *x;
                     return Status::Ok();
                   });
  parser->AddSwitch("resume", "continue the run in --out from its last checkpoint",
                    [this] { options.resume = true; });
  parser->AddValue(
      "run-id", "ID",
      "the run this process belongs to (default 'default'): its DDS partition is airdrop.ID, "
      "and samples from outside the run are ignored",
      [this](const std::string& v) {
        if (v.empty() || v.size() > 64 ||
            v.find_first_not_of(
                "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") !=
                std::string::npos) {
          return Status::Error("expected 1..64 characters of letters, digits, '_', '-', '.'");
        }
        options.run_id = v;
        return Status::Ok();
      });
  parser->AddSwitch(
      "secure",
      "DDS Security: authenticate (PKI-DH), check permissions, encrypt (AES-GCM); identities "
      "from --security-dir",
      [this] { options.secure = true; });
  parser->AddValue(
      "security-dir", "DIR",
      "identities, governance and permissions made by deploy/security/make_security.sh "
      "(default $AIRDROP_SECURITY_DIR, else deploy/security/pki); implies --secure",
      [this](const std::string& v) {
        options.security_dir = v;
        options.secure = true;
        return Status::Ok();
      });
  RegisterNetworkFlags(parser, &options.network);
}

void RegisterNetworkFlags(FlagParser* parser, NetworkOptions* network) {
  parser->AddValue(
      "transport", "KIND",
      "shm+udp (default: shared memory to processes on this host, UDPv4 to other hosts) or udp "
      "(UDPv4 only)",
      [network](const std::string& v) {
        auto t = ParseTransport(v);
        if (!t.ok()) return t.status();
        network->transport = *t;
        return Status::Ok();
      });
  parser->AddValue(
      "discovery-server", "HOST:PORT",
      "discover peers through the Fast DDS discovery server at HOST:PORT (`fastdds discovery -i 0 "
      "-l HOST -p PORT`, or deploy/run_node.sh --role discovery) instead of multicast",
      [network](const std::string& v) {
        auto e = ParseHostPort(v);
        if (!e.ok()) return e.status();
        network->discovery_server = v;
        return Status::Ok();
      });
  parser->AddValue(
      "peers", "HOST[,HOST...]",
      "unicast discovery: announce to these hosts (every host of the run, this one included; "
      "HOST or HOST:PORT), for networks without multicast",
      [network](const std::string& v) {
        auto p = ParsePeers(v);
        if (!p.ok()) return p.status();
        network->peers.push_back(v);
        return Status::Ok();
      });
  parser->AddSwitch(
      "statistics",
      "publish Fast DDS's statistics topics (_fastdds_statistics_*: latency, throughput, resent "
      "data, lost packets), as eProsima's Fast DDS Monitor and airdrop-spy --statistics read them",
      [network] { network->statistics = true; });
}

StatusOr<config::RunConfig> RunFlags::Build() const {
  return config::BuildConfig(config_file_, task_, overrides_);
}

StatusOr<config::RunConfig> RunFlags::ApplyToSaved(const config::RunConfig& saved) const {
  if (!config_file_.empty()) {
    return Status::Error("--config " + config_file_ +
                         ": a saved policy carries its own configuration; change evaluation "
                         "fields with --set");
  }
  if (task_ != config::TASK_UNSPECIFIED && task_ != saved.task()) {
    return Status::Error("--task " + config::TaskName(task_) + ": the policy was trained for " +
                         config::TaskName(saved.task()));
  }
  config::RunConfig cfg = saved;
  for (const std::string& assignment : overrides_) {
    std::string field = assignment.substr(0, assignment.find('='));
    field.erase(0, field.find_first_not_of(" \t"));
    field.erase(field.find_last_not_of(" \t") + 1);
    const std::string section = field.substr(0, field.find('.'));
    if (section == "seed" || section == "agent" || section == "noise" || section == "replay" ||
        section == "schedule") {
      std::string flag = "--set " + assignment;
      if (section == "seed") flag = "--seed";
      if (field == "schedule.episodes") flag = "--episodes";
      if (field == "replay.prioritized") flag = "--replay";
      return Status::Error(flag + ": " + field +
                           " only steers training and has no effect on evaluating a saved policy" +
                           (section == "seed" ? " (the evaluation seed is --eval-seed)"
                            : field == "schedule.episodes"
                                ? " (the number of test episodes is --eval-episodes)"
                            : field == "agent.action_repeat"
                                ? " (how often the tested policy decides is eval.action_repeat)"
                                : ""));
    }
    if (section == "task") {
      return Status::Error("--set " + assignment + ": the policy was trained for " +
                           config::TaskName(saved.task()));
    }
    if (field == "env.observe_planner" || field == "env.observe_edges") {
      return Status::Error("--set " + assignment + ": " + field +
                           " changes the observation the policy's network reads; it was trained "
                           "with the rows its configuration names");
    }
    if (Status s = config::ApplyOverride(&cfg, assignment); !s.ok()) return s;
  }
  if (Status s = config::Validate(cfg); !s.ok()) return s;
  return cfg;
}

}  // namespace airdrop::cli
