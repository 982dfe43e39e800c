// The flags every program has (common/runtime/cli.h): --version, --log-level,
// errors that name the flag, and run flags applied to a saved policy's
// configuration.
#include "common/runtime/cli.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <fstream>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "common/config/config.h"
#include "common/sim/uav_env.h"

namespace airdrop::cli {
namespace {

int ParseArgs(FlagParser& parser, std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  int code = -1;
  return parser.Parse(static_cast<int>(argv.size()), argv.data(), &code) ? -1 : code;
}

TEST(Cli, VersionIsTheProjectsAndExitsZero) {
  EXPECT_STREQ(Version(), AIRDROP_TEST_VERSION);
  FlagParser parser("prog", "a test");
  testing::internal::CaptureStdout();
  EXPECT_EQ(ParseArgs(parser, {"prog", "--version"}), 0);
  EXPECT_EQ(testing::internal::GetCapturedStdout(),
            std::string("prog ") + AIRDROP_TEST_VERSION + "\n");
}

TEST(Cli, LogLevelSetsSpdlogAndRejectsUnknownLevels) {
  FlagParser parser("prog", "a test");
  EXPECT_EQ(ParseArgs(parser, {"prog", "--log-level", "warn"}), -1);  // parsed, go on
  EXPECT_EQ(spdlog::get_level(), spdlog::level::warn);
  EXPECT_EQ(ParseArgs(parser, {"prog", "--log-level=error"}), -1);
  EXPECT_EQ(spdlog::get_level(), spdlog::level::err);
  spdlog::set_level(spdlog::level::info);
  testing::internal::CaptureStderr();
  EXPECT_EQ(ParseArgs(parser, {"prog", "--log-level", "loud"}), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--log-level"), std::string::npos) << err;
  EXPECT_NE(err.find("'loud'"), std::string::npos) << err;
  EXPECT_FALSE(ParseLogLevel("").ok());
  EXPECT_TRUE(ParseLogLevel("trace").ok());
}

TEST(Cli, HelpListsTheBuiltInFlags) {
  FlagParser parser("prog", "a test");
  const std::string usage = parser.Usage();
  for (const char* flag : {"--help", "--version", "--log-level"}) {
    EXPECT_NE(usage.find(flag), std::string::npos) << flag << " missing from:\n" << usage;
  }
}

// airdrop-eval --policy: run flags apply to the policy's saved
// configuration or are refused, never silently ignored.
StatusOr<config::RunConfig> SavedWith(const std::vector<std::string>& flags) {
  auto saved = config::BuildConfig("", config::GUIDANCE, {});
  EXPECT_TRUE(saved.ok());
  FlagParser parser("prog", "a test");
  RunFlags run;
  run.Register(&parser);
  std::vector<std::string> args{"prog"};
  args.insert(args.end(), flags.begin(), flags.end());
  EXPECT_EQ(ParseArgs(parser, args), -1);
  return run.ApplyToSaved(*saved);
}

TEST(Cli, SavedPolicyTakesEvaluationOverrides) {
  auto cfg = SavedWith(
      {"--task", "guidance", "--set", "eval.episodes=17", "--set", " reward.w_distance = 0.75"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_EQ(cfg->task(), config::GUIDANCE);
  EXPECT_EQ(cfg->eval().episodes(), 17);
  EXPECT_DOUBLE_EQ(cfg->reward().w_distance(), 0.75);
}

// How often the tested policy decides is evaluation's: eval.action_repeat,
// not the training's agent.action_repeat.
TEST(Cli, SavedPolicyCanBeTestedAtAnotherActionRepeat) {
  auto cfg = SavedWith({"--set", "eval.action_repeat=4"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_EQ(cfg->eval().action_repeat(), 4);
  EXPECT_EQ(EnvParams::ForEvaluation(*cfg).action_repeat, 4);
  auto as_trained = SavedWith({"--set", "eval.action_repeat=0"});
  ASSERT_TRUE(as_trained.ok()) << as_trained.status().message();
  EXPECT_EQ(EnvParams::ForEvaluation(*as_trained).action_repeat,
            as_trained->agent().action_repeat());
  auto training = SavedWith({"--set", "agent.action_repeat=4"});
  ASSERT_FALSE(training.ok());
  EXPECT_NE(training.status().message().find("eval.action_repeat"), std::string::npos)
      << training.status().message();
}

// spec §6: a guidance policy can be tested in wind (its observation has none).
TEST(Cli, SavedGuidancePolicyCanBeTestedInWind) {
  auto cfg = SavedWith({"--set", "env.wind_max_mps=15", "--set", "env.wind_gusts=true"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_EQ(cfg->env().wind_max_mps(), 15.0);
  EXPECT_TRUE(cfg->env().wind_gusts());
  auto too_strong = SavedWith({"--set", "env.wind_max_mps=250"});
  ASSERT_FALSE(too_strong.ok());
  EXPECT_NE(too_strong.status().message().find("env.wind_max_mps must be < env.speed_mps"),
            std::string::npos)
      << too_strong.status().message();
}

TEST(Cli, TaskFlagTakesEveryTask) {
  for (const char* name : {"turn_round", "guidance", "drop"}) {
    FlagParser parser("prog", "a test");
    RunFlags run;
    run.Register(&parser);
    ASSERT_EQ(ParseArgs(parser, {"prog", "--task", name}), -1) << name;
    auto cfg = run.Build();
    ASSERT_TRUE(cfg.ok()) << cfg.status().message();
    EXPECT_EQ(config::TaskName(cfg->task()), name);
  }
  FlagParser parser("prog", "a test");
  RunFlags run;
  run.Register(&parser);
  EXPECT_NE(parser.Usage().find("turn_round|guidance|drop"), std::string::npos);
  testing::internal::CaptureStderr();
  EXPECT_EQ(ParseArgs(parser, {"prog", "--task", "landing"}), 2);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("expected turn_round, guidance or drop"),
            std::string::npos);
}

TEST(Cli, SavedPolicyRefusesAnotherTaskTrainingOnlyFlagsAndAnotherObservation) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--task", "turn_round"}, "trained for guidance"},
      {{"--task", "drop"}, "trained for guidance"},
      {{"--set", "task=turn_round"}, "trained for guidance"},
      {{"--seed", "3"}, "--eval-seed"},
      {{"--episodes", "10"}, "--eval-episodes"},
      {{"--replay", "uniform"}, "--replay"},
      {{"--set", "agent.actor_lr=1e-3"}, "only steers training"},
      {{"--set", " schedule.k = 3"}, "schedule.k"},
      {{"--config", "x.cfg"}, "carries its own configuration"},
      {{"--set", "eval.episodes=0"}, "eval.episodes"},  // validated after applying
      {{"--set", "eval.nonsense=1"}, "eval.nonsense"},
      {{"--set", "env.observe_edges=true"}, "changes the observation the policy's network reads"},
      {{"--set", "env.observe_planner=true"}, "changes the observation the policy's network reads"},
  };
  for (const auto& [args, expected] : cases) {
    auto cfg = SavedWith(args);
    ASSERT_FALSE(cfg.ok()) << args.back();
    EXPECT_NE(cfg.status().message().find(expected), std::string::npos)
        << args.back() << ": " << cfg.status().message();
  }
}

// One default task for every program (README: the main job trains guidance).
TEST(Cli, TaskDefaultsToGuidanceUnlessTheConfigFileNamesOne) {
  const std::string with_task = ::testing::TempDir() + "cli_test_drop.cfg";
  const std::string without_task = ::testing::TempDir() + "cli_test_seed.cfg";
  std::ofstream(with_task) << "task: DROP\n";
  std::ofstream(without_task) << "seed: 9\n";
  const std::vector<std::pair<std::vector<std::string>, config::Task>> cases = {
      {{}, config::GUIDANCE},
      {{"--config", with_task}, config::DROP},
      {{"--config", without_task}, config::GUIDANCE},
      {{"--set", "task=turn_round"}, config::TURN_ROUND},
      {{"--config", with_task, "--task", "turn_round"}, config::TURN_ROUND},
  };
  for (const auto& [flags, task] : cases) {
    FlagParser parser("prog", "a test");
    RunFlags run;
    run.Register(&parser);
    std::vector<std::string> args{"prog"};
    args.insert(args.end(), flags.begin(), flags.end());
    ASSERT_EQ(ParseArgs(parser, args), -1);
    auto cfg = run.Build();
    ASSERT_TRUE(cfg.ok()) << cfg.status().message();
    EXPECT_EQ(cfg->task(), task) << (flags.empty() ? "no flags" : flags.back());
    EXPECT_NE(parser.Usage().find("(default guidance"), std::string::npos) << parser.Usage();
  }
}

TEST(Cli, UsageErrorsNameTheFlagAndTheValue) {
  FlagParser parser("prog", "a test");
  ProcessFlags process;
  process.Register(&parser, "output");
  const auto error = [&](std::initializer_list<const char*> args) {
    std::vector<const char*> argv{"prog"};
    for (const char* arg : args) argv.push_back(arg);
    auto parsed = parser.ParseArgs(static_cast<int>(argv.size()), argv.data());
    return parsed.ok() ? std::string("(parsed)") : parsed.status().message();
  };
  EXPECT_EQ(error({"--domain", "999"}), "bad --domain '999': must be in [0, 232]");
  EXPECT_EQ(error({"--domain"}), "flag '--domain' needs a value (D)");
  EXPECT_EQ(error({"--resume=yes"}), "flag '--resume' takes no value");
  EXPECT_EQ(error({"--bogus"}), "unknown flag '--bogus' (see --help)");
  EXPECT_EQ(error({"-v"}), "unknown flag '-v' (see --help)");
  EXPECT_EQ(error({"extra"}), "unexpected argument 'extra' (see --help)");
  EXPECT_EQ(error({"--security-dir="}), "bad --security-dir '': want a folder");
  EXPECT_NE(error({"--run-id", "run/1"}).find("has the character '/'"), std::string::npos);
  EXPECT_EQ(error({"--domain=3", "--run-id", "r1"}), "(parsed)");
  EXPECT_EQ(process.options.domain, 3);
  EXPECT_EQ(process.options.run_id, "r1");
}

TEST(Cli, HelpContinuesAFlagsHelpUnderItsColumn) {
  FlagParser parser("prog", "a test");
  parser.AddSwitch("two-lines", "first line\nsecond line", [] {});
  parser.SetSynopsis("--two-lines");
  const std::string usage = parser.Usage();
  EXPECT_EQ(usage.rfind("usage: prog --two-lines\n", 0), 0u) << usage;
  EXPECT_NE(usage.find("  --two-lines                first line\n"
                       "                             second line\n"),
            std::string::npos)
      << usage;
  parser.SetHelp("two-lines", "one line");
  EXPECT_NE(parser.Usage().find("  --two-lines                one line\n"), std::string::npos);
}

// What deploy/lib/cluster.sh reads instead of keeping defaults of its own.
TEST(Cli, PrintFlagsGivesEveryFlagsValueAndRunsNothing) {
  FlagParser parser("prog", "a test");
  RunFlags run;
  run.Register(&parser);
  ProcessFlags process;
  process.Register(&parser, "output");
  struct Options {
    ProcessOptions process;
  } options;
  options.process.out_dir = "runs/default-out";
  std::vector<std::string> args = {"prog",    "--print-flags", "--domain", "3",       "--replay",
                                   "uniform", "--peers",       "10.0.0.1", "--peers", "10.0.0.2"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  bool ran = false;
  testing::internal::CaptureStdout();
  const int code = ParseAndRun(parser, run, process, options, static_cast<int>(argv.size()),
                               argv.data(), "prog", [&](const config::RunConfig&, const Options&) {
                                 ran = true;
                                 return 1;
                               });
  const std::string printed = testing::internal::GetCapturedStdout();
  EXPECT_EQ(code, 0);
  EXPECT_FALSE(ran);
  const auto guidance = config::DefaultConfig(config::GUIDANCE);
  for (const std::string& line :
       {std::string("task=guidance"), std::string("replay=uniform"),
        "seed=" + std::to_string(guidance.seed()),
        "episodes=" + std::to_string(guidance.schedule().episodes()), std::string("domain=3"),
        std::string("out=runs/default-out"), std::string("peer-timeout=300"),
        std::string("run-id=default"), std::string("secure=false"),
        std::string("transport=shm+udp"), std::string("peers=10.0.0.1,10.0.0.2"),
        std::string("statistics=false")}) {
    EXPECT_NE(printed.find(line + "\n"), std::string::npos) << line << " missing from:\n"
                                                            << printed;
  }
}

}  // namespace
}  // namespace airdrop::cli
