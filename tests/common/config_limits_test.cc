// The configuration's validators are the limits of the components built from
// it: what config validation refuses the replay table (or Ddpg) refuses with
// the same message, and a boundary value one accepts the other accepts.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/config/config_validate.h"
#include "learner/ddpg.h"
#include "replay/replay_table.h"
#include "replay/table_config.h"

namespace airdrop {
namespace {

config::RunConfig With(config::Task task, const std::vector<std::string>& assignments) {
  config::RunConfig cfg = config::DefaultConfig(task);
  for (const std::string& assignment : assignments) {
    const Status applied = config::ApplyOverride(&cfg, assignment);
    EXPECT_TRUE(applied.ok()) << assignment << ": " << applied.message();
  }
  return cfg;
}

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "\"" << text << "\"\n  does not contain \"" << part << "\"";
}

TEST(ReplayLimits, ConfigRefusesWhatTheTableRefusesWithTheSameMessage) {
  struct Case {
    std::string assignment;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"replay.alpha=1.5", "replay.alpha must be in [0, 1] (got 1.5)"},
      {"replay.alpha=-0.1", "replay.alpha must be in [0, 1] (got -0.1)"},
      {"replay.priority_eps=0", "replay.priority_eps must be > 0 (got 0)"},
      {"replay.capacity=0", "replay.capacity must be >= 1 (got 0)"},
      {"replay.samples_per_insert_tolerance=0",
       "replay.samples_per_insert_tolerance must be >= max(1, replay.batch_size / "
       "replay.learn_every) = 1 (got 0)"},
  };
  for (const Case& c : cases) {
    const config::RunConfig cfg = With(config::GUIDANCE, {c.assignment});
    const Status valid = config::Validate(cfg);
    ASSERT_FALSE(valid.ok()) << c.assignment;
    EXPECT_TRUE(Contains(valid.message(), c.expected)) << c.assignment;
    const auto table = replay::MakeReplayTable(cfg, 3);
    ASSERT_FALSE(table.ok()) << c.assignment;
    EXPECT_TRUE(Contains(table.status().message(), c.expected)) << c.assignment;
  }
  // The table on its own options keeps the same alpha limit.
  replay::ReplayTableOptions options{.capacity = 8, .state_dim = 3, .alpha = 1.5};
  const auto table = replay::ReplayTable::Create(options, replay::SelectorKind::kPrioritized,
                                                 replay::RateLimiter::Create(1, 1, 1).value());
  ASSERT_FALSE(table.ok());
  EXPECT_TRUE(Contains(table.status().message(), "replay.alpha must be in [0, 1]"));
}

TEST(ReplayLimits, BoundaryValuesAreAcceptedByConfigAndTable) {
  const std::vector<std::vector<std::string>> boundaries = {
      {"replay.alpha=0"},
      {"replay.alpha=1"},
      {"replay.prioritized=false", "replay.alpha=1"},
      {"replay.min_size=10000"},
      {"replay.capacity=64", "replay.min_size=64"},  // batch = min_size = capacity
      {"replay.samples_per_insert_tolerance=1"},     // k / K = 1
      {"replay.learn_every=16", "replay.samples_per_insert_tolerance=4"},  // k / K = 4
      {"replay.batch_size=4096", "replay.min_size=4096"},
  };
  for (const std::vector<std::string>& assignments : boundaries) {
    const config::RunConfig cfg = With(config::GUIDANCE, assignments);
    const Status valid = config::Validate(cfg);
    EXPECT_TRUE(valid.ok()) << assignments.back() << ": " << valid.message();
    const auto table = replay::MakeReplayTable(cfg, 3);
    EXPECT_TRUE(table.ok()) << assignments.back() << ": " << table.status().message();
  }
}

TEST(AgentLimits, DdpgIsBuiltFromEveryBoundaryTheConfigAccepts) {
  const std::vector<std::string> boundaries = {
      "agent.tau=1",      "agent.gamma=0",      "agent.gamma=1",        "agent.policy_delay=1",
      "agent.actor_lr=1", "agent.adam_beta1=0", "agent.adam_eps=1e-30", "agent.grad_clip_norm=0"};
  for (const std::string& assignment : boundaries) {
    const config::RunConfig cfg = With(config::TURN_ROUND, {assignment});
    const Status valid = config::Validate(cfg);
    ASSERT_TRUE(valid.ok()) << assignment << ": " << valid.message();
    const Ddpg ddpg(DdpgOptions::FromConfig(cfg));
    EXPECT_EQ(ddpg.options().state_dim, 2) << assignment;
  }
  const config::RunConfig deep =
      With(config::TURN_ROUND, {"agent.actor_hidden=1,1,1,1,1,1,1,1,1,1,1,1,1,1"});
  ASSERT_TRUE(config::Validate(deep).ok());
  EXPECT_EQ(Ddpg(DdpgOptions::FromConfig(deep)).actor().LayerSizes().size(),
            16u);  // the weights message's MAX_LAYERS
}

TEST(AgentLimitsDeathTest, DdpgRefusesAConfigThatFailedValidation) {
  const config::RunConfig cfg = With(config::TURN_ROUND, {"agent.policy_delay=0"});
  ASSERT_FALSE(config::Validate(cfg).ok());
  EXPECT_DEATH(DdpgOptions::FromConfig(cfg), "agent.policy_delay must be >= 1 \\(got 0\\)");
}

}  // namespace
}  // namespace airdrop
