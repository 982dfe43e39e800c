// The policy runtime (common/policy/policy.h): its load errors, and that a
// policy written by the training code, loaded back, observes and acts as
// the training code does.
#include "common/policy/policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/nn/mlp.h"
#include "common/rl/evaluation.h"
#include "common/rl/networks.h"
#include "common/sim/uav_env.h"
#include "learner/run_artifacts.h"

namespace airdrop {
namespace {

class PolicyTest : public ::testing::Test {
 protected:
  void TearDown() override { std::remove(path_.c_str()); }

  const std::string& Write(const std::string& bytes) {
    std::ofstream(path_, std::ios::binary | std::ios::trunc) << bytes;
    return path_;
  }

  const std::string path_ = ::testing::TempDir() + "airdrop_policy_test_" +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".pb";
};

config::RunConfig Config(config::Task task) {
  const StatusOr<config::RunConfig> cfg = config::BuildConfig("", task, {});
  EXPECT_TRUE(cfg.ok()) << cfg.status().message();
  return *cfg;
}

// A policy as the learner writes it: the initial actor of `cfg`.
model::PolicyProto Written(const config::RunConfig& cfg) {
  return MakePolicyProto(cfg, MakeInitialActor(cfg), 7, "initial actor");
}

// The message of a failed Load, or "" if it loaded.
std::string LoadError(const std::string& path) {
  const StatusOr<Policy> policy = Policy::Load(path);
  return policy.ok() ? "" : policy.status().message();
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST_F(PolicyTest, LoadNamesAMissingFile) {
  const std::string missing = ::testing::TempDir() + "no_such_folder/policy.pb";
  const std::string error = LoadError(missing);
  EXPECT_TRUE(Contains(error, "cannot read " + missing + ": No such file")) << error;
}

TEST_F(PolicyTest, LoadRefusesGarbage) {
  const std::string error = LoadError(Write("\xff\xff\xff\xff not a policy"));
  EXPECT_EQ(error, path_ + " is not a valid airdrop.model.PolicyProto");
}

TEST_F(PolicyTest, LoadRefusesAFileCutShort) {
  const std::string bytes = Written(Config(config::GUIDANCE)).SerializeAsString();
  const std::string error = LoadError(Write(bytes.substr(0, bytes.size() / 2)));
  EXPECT_EQ(error, path_ + " is not a valid airdrop.model.PolicyProto");
}

TEST_F(PolicyTest, LoadRefusesAPolicyWithoutConfiguration) {
  model::PolicyProto proto = Written(Config(config::GUIDANCE));
  proto.clear_config_text();
  const std::string error = LoadError(Write(proto.SerializeAsString()));
  EXPECT_EQ(error, path_ + " holds no configuration (its config_text is empty)");
}

TEST_F(PolicyTest, LoadRefusesAConfigurationThatDoesNotParse) {
  model::PolicyProto proto = Written(Config(config::GUIDANCE));
  proto.set_config_text("task: GUIDANCE\nenv { speed_mps: fast }\n");
  const std::string error = LoadError(Write(proto.SerializeAsString()));
  EXPECT_TRUE(Contains(error, path_ + " holds no valid configuration (line 2, column")) << error;
}

TEST_F(PolicyTest, LoadRefusesAConfigurationWithoutTask) {
  model::PolicyProto proto = Written(Config(config::GUIDANCE));
  proto.set_config_text("task: TASK_UNSPECIFIED\nenv { speed_mps: 200 }\n");
  const std::string error = LoadError(Write(proto.SerializeAsString()));
  EXPECT_EQ(error, path_ + " holds a configuration that names no task");
}

TEST_F(PolicyTest, LoadRefusesANetworkOfTheWrongInputSize) {
  // A guidance actor (3 inputs) under drop's configuration (8 rows).
  model::PolicyProto proto = Written(Config(config::DROP));
  *proto.mutable_actor() = MakeInitialActor(Config(config::GUIDANCE)).ToProto();
  const std::string error = LoadError(Write(proto.SerializeAsString()));
  EXPECT_EQ(error, path_ +
                       ": network shape does not fit task drop (the network maps 3 rows to 1; the "
                       "task observes 8 rows and takes one command)");
}

TEST_F(PolicyTest, LoadRefusesAnInvalidNetwork) {
  model::PolicyProto proto = Written(Config(config::GUIDANCE));
  proto.mutable_actor()->mutable_layers(0)->add_bias(1.0f);
  const std::string error = LoadError(Write(proto.SerializeAsString()));
  EXPECT_TRUE(Contains(error, path_ + ": ")) << error;
  EXPECT_FALSE(Contains(error, "network shape")) << error;
}

TEST_F(PolicyTest, FromProtoReadsWhatTheLearnerWrites) {
  const config::RunConfig cfg = Config(config::DROP);
  const StatusOr<Policy> policy = Policy::FromProto(Written(cfg));
  ASSERT_TRUE(policy.ok()) << policy.status().message();
  EXPECT_EQ(policy->task().id(), config::DROP);
  EXPECT_EQ(policy->observation_size(), 8);
  EXPECT_EQ(policy->note(), "initial actor");
  EXPECT_EQ(policy->config().SerializeAsString(), cfg.SerializeAsString());
  // Tested as the configuration says: every eval.action_repeat steps.
  EXPECT_EQ(policy->params().action_repeat, 1);
  EXPECT_EQ(cfg.agent().action_repeat(), 4);
}

// 50 evaluation episodes, stepped with the actions of the training code's
// MlpPolicy on the environment's observations: at every step the loaded
// policy observes the same rows from each state, ActBatch gives MlpPolicy's
// actions exactly, and Act MlpPolicy's action for each column within 1e-6:
// Act runs one column (Eigen's matrix-vector product), MlpPolicy the batch
// (matrix-matrix), which round apart in the last bits (about 1e-7 at most,
// at most steps).
void ExpectTheSameActionsAsTraining(config::Task task, const std::string& path) {
  const config::RunConfig cfg = Config(task);
  Mlp actor = MakeInitialActor(cfg);
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      << MakePolicyProto(cfg, actor, 7, "initial actor").SerializeAsString();
  StatusOr<Policy> policy = Policy::Load(path);
  ASSERT_TRUE(policy.ok()) << policy.status().message();

  constexpr int kEpisodes = 50;
  const EnvParams& params = policy->params();
  VecEnv env(params, kEpisodes);
  const int dim = env.obs_dim();
  ASSERT_EQ(policy->observation_size(), dim);
  for (int i = 0; i < kEpisodes; ++i) env.Reset(i, cfg.eval().seed(), static_cast<uint64_t>(i));
  const BatchPolicy training = MlpPolicy(&actor);
  std::vector<float> batch(static_cast<size_t>(kEpisodes * dim)), column(static_cast<size_t>(dim));
  std::vector<float> expected(kEpisodes), batched(kEpisodes);
  StepOutput out;
  int64_t steps = 0, rounded_apart = 0;
  double largest_difference = 0;
  for (int t = 0; t < params.max_steps; ++t) {
    env.Observe(batch.data());
    training(ConstMatrixMap(batch.data(), dim, kEpisodes), expected.data());
    policy->ActBatch(batch.data(), kEpisodes, batched.data());
    for (int i = 0; i < kEpisodes; ++i) {
      if (env.over(i)) continue;
      ++steps;
      const float* seen = batch.data() + static_cast<ptrdiff_t>(i) * dim;
      policy->Observe(env.state(i), column.data());
      for (int r = 0; r < dim; ++r) ASSERT_EQ(column[r], seen[r]) << "row " << r << " step " << t;
      const float action = policy->Act(column.data());
      largest_difference =
          std::max(largest_difference, std::abs(static_cast<double>(action) - expected[i]));
      if (action != expected[i]) ++rounded_apart;
      ASSERT_NEAR(action, expected[i], 1e-6) << "episode " << i << " step " << t;
      ASSERT_EQ(batched[i], expected[i]) << "episode " << i << " step " << t;
    }
    env.Step(expected.data(), &out);
  }
  EXPECT_GT(steps, 10000);
  std::printf("%s: %lld steps, %lld with Act != MlpPolicy, largest difference %.3g\n",
              config::TaskName(task).c_str(), static_cast<long long>(steps),
              static_cast<long long>(rounded_apart), largest_difference);
}

TEST_F(PolicyTest, ActsAsTheTrainingCodeOnGuidance) {
  ExpectTheSameActionsAsTraining(config::GUIDANCE, path_);
}

TEST_F(PolicyTest, ActsAsTheTrainingCodeOnDrop) {
  ExpectTheSameActionsAsTraining(config::DROP, path_);
}

}  // namespace
}  // namespace airdrop
