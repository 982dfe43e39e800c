#include "common/runtime/cli.h"

#include <google/protobuf/text_format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <optional>

#include "common/base/parse.h"
#include "common/base/strings.h"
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
  AIRDROP_CHECK(flags_.count(name) == 0);
  flags_[name] = {value_name, help, std::move(on_value), nullptr};
  order_.push_back(name);
}

void FlagParser::AddSwitch(const std::string& name, const std::string& help,
                           std::function<void()> on_set) {
  AIRDROP_CHECK(flags_.count(name) == 0);
  flags_[name] = {"", help, nullptr, std::move(on_set)};
  order_.push_back(name);
}

void FlagParser::AllowPositional(const std::string& name, const std::string& help,
                                 std::function<Status(const std::string&)> on_value) {
  positional_name_ = name;
  positional_help_ = help;
  on_positional_ = std::move(on_value);
}

void FlagParser::SetHelp(const std::string& name, const std::string& help) {
  auto it = flags_.find(name);
  AIRDROP_CHECK(it != flags_.end());
  it->second.help = help;
}

std::string FlagParser::Usage() const {
  constexpr size_t kHelpColumn = 29;
  const auto line = [&](std::string left, const std::string& help) {
    // A name too long for its column keeps one space before the help.
    if (left.size() + 1 < kHelpColumn) left.resize(kHelpColumn - 1, ' ');
    left += ' ';
    for (char c : help) {
      left += c;
      if (c == '\n') left.append(kHelpColumn, ' ');
    }
    return left + "\n";
  };
  const bool positional = static_cast<bool>(on_positional_);
  std::string u =
      "usage: " + program_ + " " +
      (!synopsis_.empty() ? synopsis_
                          : "[flags]" + (positional ? " [" + positional_name_ + " ...]" : "")) +
      "\n" + summary_ + "\n\nflags:\n";
  for (const std::string& name : order_) {
    const Flag& f = flags_.at(name);
    u += line("  --" + name + (f.value_name.empty() ? "" : " " + f.value_name), f.help);
  }
  u += line("  --version", "print the version and exit");
  u += line("  --help", "print this help and exit");
  if (positional) u += "\n" + positional_name_ + ": " + positional_help_ + "\n";
  return u;
}

StatusOr<FlagParser::Request> FlagParser::ParseArgs(int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") return Request::kHelp;
    if (arg == "--version") return Request::kVersion;
    if (arg.size() > 1 && arg[0] == '-' && arg[1] != '-') {
      return Status::Error("unknown flag '" + arg + "' (see --help)");
    }
    if (arg.rfind("--", 0) != 0) {
      if (!on_positional_) {
        return Status::Error("unexpected argument '" + arg + "' (see --help)");
      }
      if (Status s = on_positional_(arg); !s.ok()) return s;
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
      return Status::Error("unknown flag '--" + name + "' (see --help)");
    }
    Flag& f = it->second;
    if (f.on_set) {
      if (has_value) return Status::Error("flag '--" + name + "' takes no value");
      f.on_set();
      continue;
    }
    if (!has_value) {
      if (i + 1 >= argc) {
        return Status::Error("flag '--" + name + "' needs a value (" + f.value_name + ")");
      }
      value = argv[++i];
    }
    if (Status s = f.on_value(value); !s.ok()) {
      return Status::Error("bad --" + name + " '" + value + "': " + s.message());
    }
  }
  return Request::kRun;
}

int FlagParser::Print(const StatusOr<Request>& request) const {
  if (!request.ok()) {
    std::fprintf(stderr, "%s: %s\n", program_.c_str(), request.status().message().c_str());
    return 2;
  }
  if (*request == Request::kHelp) std::fputs(Usage().c_str(), stdout);
  if (*request == Request::kVersion) std::printf("%s %s\n", program_.c_str(), Version());
  return 0;
}

bool FlagParser::Parse(int argc, char** argv, int* exit_code) {
  const StatusOr<Request> request = ParseArgs(argc, argv);
  if (request.ok() && *request == Request::kRun) return true;
  *exit_code = Print(request);
  return false;
}

StatusOr<long long> ParseInt(const std::string& text, long long min, long long max) {
  return ParseNumberIn<long long>(text, min, max);
}

StatusOr<double> ParseDouble(const std::string& text) {
  if (text.empty()) return Status::Error("empty value, expected a number");
  const std::optional<double> v = ParseNumber<double>(text);
  if (!v || !std::isfinite(*v)) return Status::Error("not a finite number");
  return *v;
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
  parser->AddValue("task", "turn_round|guidance|drop",
                   "the task (default " + config::TaskName(kDefaultTask) +
                       ", unless the --config file names one)",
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
  RegisterDomainFlag(parser, &options.domain);
  RegisterQosFlag(parser, &options.qos_file);
  parser->AddValue("out", "DIR", out_help, [this](const std::string& v) {
    options.out_dir = v;
    return Status::Ok();
  });
  parser->AddValue("peer-timeout", "SEC",
                   "exit non-zero when a peer it needs is missing this long (default " +
                       strings::Format(ProcessOptions{}.peer_timeout_s) + ")",
                   [this](const std::string& v) {
                     auto x = ParseDouble(v);
                     if (!x.ok()) return x.status();
                     if (!(*x > 0)) return Status::Error("must be > 0");
                     options.peer_timeout_s = *x;
                     return Status::Ok();
                   });
  parser->AddSwitch("resume", "continue the run in --out from its last checkpoint",
                    [this] { options.resume = true; });
  RegisterRunIdFlag(parser, &options.run_id);
  RegisterSecurityFlags(parser, &options.secure, &options.security_dir);
  RegisterNetworkFlags(parser, &options.network);
  parser->AddSwitch("print-flags",
                    "print the value of every run and process flag (given, else its default) as "
                    "name=value lines and exit without running",
                    [this] { print_flags = true; });
}

int PrintFlags(const config::RunConfig& cfg, const ProcessOptions& process) {
  const auto flag = [](const char* name, const std::string& value) {
    std::printf("%s=%s\n", name, value.c_str());
  };
  const auto boolean = [](bool b) { return std::string(b ? "true" : "false"); };
  flag("task", config::TaskName(cfg.task()));
  flag("replay", cfg.replay().prioritized() ? "per" : "uniform");
  flag("seed", std::to_string(cfg.seed()));
  flag("episodes", std::to_string(cfg.schedule().episodes()));
  flag("domain", std::to_string(process.domain));
  flag("qos", process.qos_file);
  flag("out", process.out_dir);
  flag("peer-timeout", strings::Format(process.peer_timeout_s));
  flag("resume", boolean(process.resume));
  flag("run-id", process.run_id);
  flag("secure", boolean(process.secure));
  flag("security-dir", process.security_dir);
  flag("transport", TransportName(process.network.transport));
  flag("discovery-server", process.network.discovery_server);
  flag("peers", strings::Join(process.network.peers, ","));
  flag("statistics", boolean(process.network.statistics));
  return 0;
}

void RegisterDomainFlag(FlagParser* parser, int* domain) {
  parser->AddValue("domain", "D", "DDS domain id (0..232, default 0)",
                   [domain](const std::string& v) {
                     auto n = ParseInt(v, 0, 232);
                     if (!n.ok()) return n.status();
                     *domain = static_cast<int>(*n);
                     return Status::Ok();
                   });
}

void RegisterQosFlag(FlagParser* parser, std::string* qos_file) {
  parser->AddValue("qos", "FILE",
                   "Fast DDS XML profiles (default: FASTRTPS_DEFAULT_PROFILES_FILE,\nelse the "
                   "installed or source-tree deploy/qos/airdrop_qos.xml)",
                   [qos_file](const std::string& v) {
                     *qos_file = v;
                     return Status::Ok();
                   });
}

void RegisterRunIdFlag(FlagParser* parser, std::string* run_id) {
  parser->AddValue(
      "run-id", "ID",
      "the run this process belongs to (default 'default'): its DDS partition is airdrop.ID, "
      "and samples from outside the run are ignored",
      [run_id](const std::string& v) {
        if (const std::string problem = RunIdProblem(v); !problem.empty()) {
          return Status::Error(problem);
        }
        *run_id = v;
        return Status::Ok();
      });
}

void RegisterSecurityFlags(FlagParser* parser, bool* secure, std::string* security_dir) {
  parser->AddSwitch(
      "secure",
      "DDS Security: authenticate (PKI-DH), check permissions, encrypt (AES-GCM); identities "
      "from --security-dir",
      [secure] { *secure = true; });
  parser->AddValue(
      "security-dir", "DIR",
      "identities, governance and permissions made by deploy/security/make_security.sh "
      "(default $AIRDROP_SECURITY_DIR, else deploy/security/pki); implies --secure",
      [secure, security_dir](const std::string& v) {
        if (v.empty()) return Status::Error("want a folder");
        *security_dir = v;
        *secure = true;
        return Status::Ok();
      });
}

void RegisterTransportFlags(FlagParser* parser, NetworkOptions* network) {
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
}

void RegisterNetworkFlags(FlagParser* parser, NetworkOptions* network) {
  RegisterTransportFlags(parser, network);
  parser->AddSwitch(
      "statistics",
      "publish Fast DDS's statistics topics (_fastdds_statistics_*: latency, throughput, resent "
      "data, lost packets), as eProsima's Fast DDS Monitor and airdrop-spy --statistics read them",
      [network] { network->statistics = true; });
}

StatusOr<config::RunConfig> RunFlags::Build() const {
  config::Task task = task_;
  if (task == config::TASK_UNSPECIFIED) {
    // The file's own task wins over the default (a --set task=... wins over
    // both, as every override does); a file that does not load fails below.
    const StatusOr<config::RunConfig> file = config_file_.empty()
                                                 ? StatusOr<config::RunConfig>(config::RunConfig())
                                                 : config::LoadConfigFile(config_file_);
    if (file.ok() && !file->has_task()) task = kDefaultTask;
  }
  return config::BuildConfig(config_file_, task, overrides_);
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
