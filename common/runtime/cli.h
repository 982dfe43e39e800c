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
// Usage errors name the flag or argument: "unknown flag '--x' (see --help)",
// "flag '--x' needs a value (N)", "flag '--x' takes no value",
// "bad --x 'value': <why>", "unexpected argument 'x' (see --help)".
class FlagParser {
 public:
  // What the command line asks for: to run, or only to print the help or
  // the version.
  enum class Request { kRun, kHelp, kVersion };

  FlagParser(std::string program, std::string summary);

  // A flag taking a value (--name VALUE or --name=VALUE). `on_value` returns
  // a non-ok Status to reject the value; the message follows "bad --name
  // 'VALUE': ". A '\n' in `help` continues it on the next line of --help.
  void AddValue(const std::string& name, const std::string& value_name, const std::string& help,
                std::function<Status(const std::string&)> on_value);
  // A boolean switch (--name).
  void AddSwitch(const std::string& name, const std::string& help, std::function<void()> on_set);
  // Arguments that are not flags (e.g. spy topics), each given to
  // `on_value`, whose error message is reported as it is. Without this,
  // such an argument is a usage error.
  void AllowPositional(const std::string& name, const std::string& help,
                       std::function<Status(const std::string&)> on_value);
  // Replaces the help of a registered flag, for a program in which a shared
  // flag (e.g. RegisterDomainFlag's) means something more particular.
  void SetHelp(const std::string& name, const std::string& help);
  // The usage line after "usage: <program> "; default "[flags]" (and the
  // positional arguments).
  void SetSynopsis(std::string synopsis) { synopsis_ = std::move(synopsis); }

  // Parses argv (argv[0] is the program) without printing anything. Flags
  // are applied in order; parsing stops at --help or --version.
  StatusOr<Request> ParseArgs(int argc, const char* const* argv);
  // ParseArgs, printing what it asks for. Returns false and sets *exit_code
  // when main should exit now: 0 after --help or --version (printed on
  // stdout), 2 on a usage error (printed on stderr as "<program>: <error>").
  bool Parse(int argc, char** argv, int* exit_code);
  // What Parse prints for `request` (or an error); returns the exit code.
  int Print(const StatusOr<Request>& request) const;
  std::string Usage() const;

 private:
  struct Flag {
    std::string value_name, help;
    std::function<Status(const std::string&)> on_value;
    std::function<void()> on_set;
  };
  std::string program_, summary_, synopsis_;
  std::map<std::string, Flag> flags_;
  std::vector<std::string> order_;
  std::string positional_name_, positional_help_;
  std::function<Status(const std::string&)> on_positional_;
};

// Flag values as numbers, strictly (common/base/parse.h): the whole string,
// range-checked; ParseDouble also refuses inf and nan ("not a finite number").
StatusOr<long long> ParseInt(const std::string& text, long long min, long long max);
StatusOr<double> ParseDouble(const std::string& text);

// The task of every program when neither --task, the --config file nor a
// --set task=... names one: the main job's (deploy/run_local.sh with no
// flags trains it). A configuration file without a task still reads as the
// schema's default (common/proto/config.proto), turn round.
inline constexpr config::Task kDefaultTask = config::GUIDANCE;

// The run flags every training process understands. Collects them, then
// Build() produces the validated configuration.
class RunFlags {
 public:
  // Registers --config, --set, --task, --seed, --episodes, --replay and
  // --check-config on `parser`.
  void Register(FlagParser* parser);
  // The configuration: the --config file (if any), then --task (default
  // kDefaultTask unless the file names a task), then the --set overrides
  // and the other flags in their order, resolved and validated.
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
// --security-dir, the network ones (--transport, --discovery-server,
// --peers, --statistics), and --print-flags.
struct ProcessFlags {
  ProcessOptions options;
  bool print_flags = false;
  // `out_help` says what the process writes into --out.
  void Register(FlagParser* parser, const std::string& out_help);
};

// --print-flags' output: the value every run and process flag takes (given,
// else its default), one "name=value" line each on stdout (booleans true or
// false, --peers joined by ','), so that the scripts (deploy/lib/cluster.sh)
// need no defaults of their own. Returns the exit code, 0.
int PrintFlags(const config::RunConfig& cfg, const ProcessOptions& process);

// The pieces of ProcessFlags, for a program that shares some of them (the
// spy). Each writes into the variables given, which must outlive the parser.
// --domain D: 0..232.
void RegisterDomainFlag(FlagParser* parser, int* domain);
// --qos FILE.
void RegisterQosFlag(FlagParser* parser, std::string* qos_file);
// --run-id ID: 1..64 letters, digits, '_', '-' or '.' (RunIdProblem).
void RegisterRunIdFlag(FlagParser* parser, std::string* run_id);
// --secure, and --security-dir DIR (not empty), which implies --secure.
void RegisterSecurityFlags(FlagParser* parser, bool* secure, std::string* security_dir);
// --transport, --discovery-server and --peers.
void RegisterTransportFlags(FlagParser* parser, NetworkOptions* network);
// RegisterTransportFlags and --statistics (publish Fast DDS's statistics).
void RegisterNetworkFlags(FlagParser* parser, NetworkOptions* network);

// The common tail of a cluster process's main: parses argv, sets
// `options.process` from the process flags (its out_dir keeps the app's
// default unless --out is given), builds the validated configuration and
// calls run(config, options). Returns the exit code: 0 after --help,
// --check-config or --print-flags, 2 on a usage or configuration error,
// else run's.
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
  if (process.print_flags) return PrintFlags(*cfg, options.process);
  return run(*cfg, options);
}

}  // namespace airdrop::cli
