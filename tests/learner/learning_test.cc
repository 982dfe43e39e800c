// End-to-end learning on the core, in one process: with the paper's schedule
// the faithful PER-DDPG (final policy) and the default configuration (best
// validated policy) must reach the issues' win rates.
#include <gtest/gtest.h>

#include "common/config.h"
#include "learner/local_trainer.h"

namespace airdrop {
namespace {

EvalResult TrainAndEvaluate(config::Task task, uint64_t seed,
                            std::vector<std::string> overrides = {}) {
  overrides.push_back("seed=" + std::to_string(seed));
  auto cfg = config::BuildConfig("", task, overrides);
  EXPECT_TRUE(cfg.ok()) << cfg.status().message();
  auto trainer = LocalTrainer::Create(*cfg, "");
  EXPECT_TRUE(trainer.ok());
  auto summary = trainer.value()->Run(nullptr);
  EXPECT_TRUE(summary.ok()) << summary.status().message();
  EXPECT_EQ(summary->episodes, static_cast<uint64_t>(cfg->schedule().episodes()));
  return summary->eval;
}

// The paper's PER-DDPG: final policy, one critic.
const std::vector<std::string> kPaper = {"schedule.keep_best_policy=false",
                                         "agent.twin_critics=false"};

TEST(Learning, TurnRoundBeatsThePaperWithinItsBudget) {
  for (uint64_t seed : {1, 2, 3}) {
    const EvalResult r = TrainAndEvaluate(config::TURN_ROUND, seed, kPaper);
    EXPECT_EQ(r.episodes, 1000);
    EXPECT_GE(r.win_rate, 0.953) << "seed " << seed;  // paper, Table 5
  }
}

TEST(Learning, UniformReplayAlsoLearnsTurnRound) {
  const EvalResult r =
      TrainAndEvaluate(config::TURN_ROUND, 4, {"replay.prioritized=false", kPaper[0], kPaper[1]});
  EXPECT_GE(r.win_rate, 0.929);  // paper UER-DDPG, Table 5
}

TEST(Learning, GuidanceReachesPaperWinRateWithinBudget) {
  const EvalResult r = TrainAndEvaluate(config::GUIDANCE, 1, kPaper);
  EXPECT_GE(r.win_rate, 0.968);
}

TEST(Learning, DefaultConfigurationBeatsThePaperOnTurnRound) {
  for (uint64_t seed : {1, 2, 3}) {
    const EvalResult r = TrainAndEvaluate(config::TURN_ROUND, seed);
    EXPECT_GE(r.win_rate, 0.953) << "seed " << seed;  // paper's PER-DDPG, Table 5
  }
}

TEST(Learning, DefaultConfigurationBeatsThePaperOnGuidance) {
  // Twin critics and the best validated policy. With the paper's single
  // critic, seed 2's training win rate collapses to 0 for a while before it
  // recovers (README, "Stable guidance").
  const EvalResult r = TrainAndEvaluate(config::GUIDANCE, 2);
  EXPECT_GE(r.win_rate, 0.968);  // paper's PER-DDPG, Table 9
}

}  // namespace
}  // namespace airdrop
