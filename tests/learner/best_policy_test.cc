// BestPolicyKeeper: periodic validation on the validation seeds and the
// choice of the policy to test (schedule.keep_best_policy, on by default).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "common/config/config.h"
#include "learner/training_log.h"

namespace airdrop {
namespace {

config::RunConfig TurnRoundConfig(const std::vector<std::string>& overrides) {
  auto cfg = config::BuildConfig("", config::TURN_ROUND, overrides);
  EXPECT_TRUE(cfg.ok()) << cfg.status().message();
  return *cfg;
}

// The default turn-round actor shape with every weight zero: a == 0, the UAV
// flies straight and almost never wins.
Mlp StraightActor(const config::RunConfig& cfg) {
  Rng rng(1);
  std::vector<int> hidden(cfg.agent().actor_hidden().begin(), cfg.agent().actor_hidden().end());
  Mlp net = Mlp::Make(2, hidden, Activation::kTanh, 1, Activation::kTanh, 64, rng);
  for (int i = 0; i < net.num_layers(); ++i) {
    net.mutable_layer(i).weight.setZero();
    net.mutable_layer(i).bias.setZero();
  }
  return net;
}

// The same shape wired as the proportional heading controller of spec §5:
// a = tanh(427 tanh(tanh(0.1 x))) ~ tanh(42.7 x) with x = delta_psi / pi,
// i.e. N_s ~ delta_psi v / (g T) clipped at N_y^max.
Mlp ProportionalActor(const config::RunConfig& cfg) {
  Mlp net = StraightActor(cfg);
  net.mutable_layer(0).weight(0, 0) = 0.1f;
  net.mutable_layer(1).weight(0, 0) = 1.0f;
  net.mutable_layer(2).weight(0, 0) = 427.0f;
  return net;
}

TEST(BestPolicyKeeper, DefaultsValidateAndKeepTheBest) {
  const auto turn = TurnRoundConfig({});
  EXPECT_TRUE(turn.schedule().keep_best_policy());
  EXPECT_EQ(turn.schedule().validate_every_episodes(), 50);
  auto guidance = config::BuildConfig("", config::GUIDANCE, {});
  ASSERT_TRUE(guidance.ok());
  EXPECT_EQ(guidance->schedule().validate_every_episodes(), 100);
}

TEST(BestPolicyKeeper, KeepingTheBestNeedsValidation) {
  auto cfg = config::BuildConfig("", config::TURN_ROUND, {"schedule.validate_every_episodes=0"});
  ASSERT_FALSE(cfg.ok());
  EXPECT_NE(cfg.status().message().find("schedule.keep_best_policy"), std::string::npos)
      << cfg.status().message();
  EXPECT_TRUE(
      config::BuildConfig("", config::TURN_ROUND,
                          {"schedule.validate_every_episodes=0", "schedule.keep_best_policy=false"})
          .ok());
}

TEST(BestPolicyKeeper, TestsTheBestValidatedPolicyNotTheLast) {
  const auto cfg =
      TurnRoundConfig({"schedule.validate_every_episodes=10", "schedule.validate_episodes=100"});
  BestPolicyKeeper keeper(cfg, "");
  Mlp good = ProportionalActor(cfg);
  Mlp bad = StraightActor(cfg);
  ASSERT_TRUE(keeper.MaybeValidate(10, &good, 100, 1.0));
  const double good_rate = keeper.last_win_rate();
  EXPECT_GT(good_rate, 0.9);
  ASSERT_TRUE(keeper.MaybeValidate(20, &bad, 200, 2.0));
  EXPECT_LT(keeper.last_win_rate(), 0.2);
  EXPECT_DOUBLE_EQ(keeper.best_win_rate(), good_rate);
  EXPECT_EQ(keeper.best_episode(), 10u);

  std::string source;
  const Mlp chosen = keeper.ChoosePolicy(bad, &source);
  EXPECT_EQ(chosen.FlatParams(), good.FlatParams());
  EXPECT_EQ(source.rfind("best validation", 0), 0u) << source;
  EXPECT_NE(source.find("episode 10"), std::string::npos) << source;
  EXPECT_DOUBLE_EQ(keeper.first_time_at_or_above(0.9), 1.0);
  EXPECT_DOUBLE_EQ(keeper.first_time_at_or_above(1.01), -1.0);
}

TEST(BestPolicyKeeper, FinalPolicyWhenNotKept) {
  const auto cfg =
      TurnRoundConfig({"schedule.validate_every_episodes=10", "schedule.validate_episodes=50",
                       "schedule.keep_best_policy=false"});
  BestPolicyKeeper keeper(cfg, "");
  Mlp good = ProportionalActor(cfg);
  Mlp bad = StraightActor(cfg);
  ASSERT_TRUE(keeper.MaybeValidate(10, &good, 0, 0.0));
  ASSERT_TRUE(keeper.MaybeValidate(20, &bad, 0, 0.0));
  EXPECT_FALSE(keeper.best().has_value());
  std::string source;
  EXPECT_EQ(keeper.ChoosePolicy(bad, &source).FlatParams(), bad.FlatParams());
  EXPECT_EQ(source, "final");
  EXPECT_EQ(keeper.best_episode(), 10u);  // still logged
}

TEST(BestPolicyKeeper, TiesGoToTheLaterPolicy) {
  const auto cfg =
      TurnRoundConfig({"schedule.validate_every_episodes=10", "schedule.validate_episodes=50"});
  BestPolicyKeeper keeper(cfg, "");
  Mlp good = ProportionalActor(cfg);
  ASSERT_TRUE(keeper.MaybeValidate(10, &good, 0, 0.0));
  ASSERT_TRUE(keeper.MaybeValidate(20, &good, 0, 0.0));
  EXPECT_EQ(keeper.best_episode(), 20u);
}

TEST(BestPolicyKeeper, ValidatesOncePerPeriodAndWritesCsv) {
  const std::string path = ::testing::TempDir() + "best_policy_validation.csv";
  std::remove(path.c_str());
  const auto cfg =
      TurnRoundConfig({"schedule.validate_every_episodes=10", "schedule.validate_episodes=20"});
  {
    BestPolicyKeeper keeper(cfg, path);
    Mlp good = ProportionalActor(cfg);
    EXPECT_FALSE(keeper.MaybeValidate(5, &good, 0, 0.0));
    EXPECT_TRUE(keeper.MaybeValidate(10, &good, 7, 0.5));
    EXPECT_FALSE(keeper.MaybeValidate(12, &good, 0, 0.0));
    EXPECT_TRUE(
        keeper.MaybeValidate(25, &good, 9, 1.5));  // one validation for the boundary 20 it passed
    EXPECT_FALSE(keeper.MaybeValidate(29, &good, 0, 0.0));
    EXPECT_TRUE(keeper.MaybeValidate(30, &good, 11, 2.5));
  }
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "episode,updates,win_rate,best_win_rate,wall_seconds");
  EXPECT_EQ(lines[2].rfind("25,9,", 0), 0u) << lines[2];
  in.close();
  std::remove(path.c_str());  // leave nothing behind in the temporary folder
}

}  // namespace
}  // namespace airdrop
