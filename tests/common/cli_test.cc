// The flags every program has (common/runtime/cli.h): --version, --log-level,
// errors that name the flag, and run flags applied to a saved policy's
// configuration.
#include "common/runtime/cli.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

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

// SPEC 6: a guidance policy can be tested in wind (its observation has none).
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

}  // namespace
}  // namespace airdrop::cli
