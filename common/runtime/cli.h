// A small command-line parser shared by every airdrop executable: declared
// flags with help text, --help, and errors that name the offending flag.
// Also the common run flags (--config, --set, --task, --seed, ...) that turn
// into a validated RunConfig through config::BuildConfig.
// Thread-safety: none; used by main() before any thread starts.
#pragma once

#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/base/status.h"
#include "common/proto/config.pb.h"
#include "common/runtime/network_options.h"
#include "common/runtime/process_options.h"

namespace airdrop::cli {

// The project's version (CMake's project(VERSION)), e.g. "0.1.0".
const char* Version();
// "trace" | "debug" | "info" | "warn" | "error" | "off" -> spdlog's level.
StatusOr<int> ParseLogLevel(const std::string& text);

// Every parser has --help, --version and --log-level LEVEL built in.
class FlagParser {
 public:
  FlagParser(std::string program, std::string summary);

  // A flag taking a value (--name VALUE or --name=VALUE). `on_value` returns
  // a non-ok Status to reject the value; the message is prefixed with the flag.
  void AddValue(const std::string& name, const std::string& value_name, const std::string& help,
                std::function<Status(const std::string&)> on_value);
  // A boolean switch (--name).
  void AddSwitch(const std::string& name, const std::string& help, std::function<void()> on_set);
  // Positional arguments are collected if allowed (e.g. spy topics).
  void AllowPositional(const std::string& name, const std::string& help);

  // Parses argv. Returns false and sets *exit_code when main should exit now:
  // 0 after --help, 2 on a usage error (printed to stderr).
  bool Parse(int argc, char** argv, int* exit_code);
  std::string Usage() const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  struct Flag {
    std::string value_name, help;
    std::function<Status(const std::string&)> on_value;
    std::function<void()> on_set;
  };
  std::string program_, summary_;
  std::map<std::string, Flag> flags_;
  std::vector<std::string> order_;
  std::string positional_name_, positional_help_;
  bool allow_positional_ = false;
  std::vector<std::string> positional_;
};

// Parses integers and doubles strictly (whole string, range-checked).
StatusOr<long long> ParseInt(const std::string& text, long long min, long long max);
StatusOr<double> ParseDouble(const std::string& text);

// The run flags every training process understands. Collects them, then
// Build() produces the validated configuration.
class RunFlags {
 public:
  // Registers --config, --set, --task, --seed, --episodes, --replay and
  // --check-config on `parser`.
  void Register(FlagParser* parser);
  StatusOr<config::RunConfig> Build() const;
  // For a program that evaluates a trained policy: `saved` is the
  // configuration the policy was trained with. --task must name its task;
  // --set applies to the fields that shape evaluation (task-independent
  // env.*, reward.*, eval.*), then the result is validated. Flags and --set
  // fields that only steer training (--config, --seed, --episodes,
  // --replay, agent.*, noise.*, replay.*, schedule.*) are refused with an
  // error that says so, rather than silently ignored.
  StatusOr<config::RunConfig> ApplyToSaved(const config::RunConfig& saved) const;
  // --check-config: validate, print the resolved configuration and exit.
  bool check_config() const { return check_config_; }

 private:
  std::string config_file_;
  config::Task task_ = config::TASK_UNSPECIFIED;
  std::vector<std::string> overrides_;
  bool check_config_ = false;
};

// --check-config's output: the resolved configuration (every default
// filled in) in protobuf text format on stdout, and "<program>: configuration
// OK" on stderr. Returns the exit code, 0.
int PrintCheckedConfig(const config::RunConfig& cfg, const char* program);

// The flags every cluster process shares, into ProcessOptions: --domain,
// --qos, --out, --peer-timeout, --resume, --run-id, --secure,
// --security-dir, and the network ones (--transport, --discovery-server,
// --peers, --statistics).
struct ProcessFlags {
  ProcessOptions options;
  // `out_help` says what the process writes into --out.
  void Register(FlagParser* parser, const std::string& out_help);
};

// Registers --transport, --discovery-server, --peers and --statistics,
// writing into *network (which must outlive the parser).
void RegisterNetworkFlags(FlagParser* parser, NetworkOptions* network);

// The common tail of a cluster process's main: parses argv, sets
// `options.process` from the process flags (its out_dir keeps the app's
// default unless --out is given), builds the validated configuration and
// calls run(config, options). Returns the exit code: 0 after --help or
// --check-config, 2 on a usage or configuration error, else run's.
template <typename Options, typename Run>
int ParseAndRun(FlagParser& parser, const RunFlags& run_flags, const ProcessFlags& process,
                Options& options, int argc, char** argv, const char* program, Run run) {
  int code = 0;
  if (!parser.Parse(argc, argv, &code)) return code;
  const std::string default_out = options.process.out_dir;
  options.process = process.options;
  if (options.process.out_dir.empty()) options.process.out_dir = default_out;
  auto cfg = run_flags.Build();
  if (!cfg.ok()) {
    std::fprintf(stderr, "%s: %s\n", program, cfg.status().message().c_str());
    return 2;
  }
  if (run_flags.check_config()) return PrintCheckedConfig(*cfg, program);
  return run(*cfg, options);
}

}  // namespace airdrop::cli
