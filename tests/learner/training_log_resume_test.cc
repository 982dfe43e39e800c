// Resuming the bookkeeping (learner/training_log.h): the episode log keeps
// exactly the rows before the checkpoint and rebuilds its counters from
// them; the validation keeper's state round-trips; write errors surface.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/base/file_io.h"
#include "common/config/config.h"
#include "learner/training_log.h"

namespace airdrop {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
  }
  return lines;
}

class TrainingLogResumeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "training_log_resume_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

// Episode i wins when i % 3 == 0; its reward is i / 10.
EpisodeRow Row(uint64_t i) {
  return {i, 0, 10 + static_cast<int>(i), i % 3 == 0 ? Outcome::kWin : Outcome::kTimeout,
          0.1 * static_cast<double>(i)};
}

void AddRows(EpisodeLog* log, uint64_t from, uint64_t to) {
  for (uint64_t i = from; i < to; ++i) {
    log->Add(Row(i), 100 * i, i, 0.5, 0.4, static_cast<double>(i));
  }
}

TEST_F(TrainingLogResumeTest, EpisodeLogResumeKeepsExactlyTheFirstNRowsAndTheirCounters) {
  const std::string path = dir_ + "/metrics.csv";
  {
    auto log = EpisodeLog::Open(path, 10);
    ASSERT_TRUE(log.ok());
    AddRows(&*log, 0, 50);
    ASSERT_TRUE(log->Flush().ok());
  }
  auto reference = EpisodeLog::Open("", 10);
  ASSERT_TRUE(reference.ok());
  AddRows(&*reference, 0, 30);

  auto resumed = EpisodeLog::Resume(path, 30, 10);
  ASSERT_TRUE(resumed.ok()) << resumed.status().message();
  EXPECT_EQ(resumed->episodes(), 30u);
  EXPECT_EQ(resumed->wins(), reference->wins());
  EXPECT_EQ(resumed->wins(), 10u);
  EXPECT_DOUBLE_EQ(resumed->recent_win_rate(), reference->recent_win_rate());
  EXPECT_NEAR(resumed->recent_mean_reward(), reference->recent_mean_reward(), 1e-9);
  std::vector<std::string> lines = Lines(path);
  ASSERT_EQ(lines.size(), 31u);
  EXPECT_EQ(lines[0] + "\n", EpisodeLog::kHeader);
  EXPECT_EQ(lines[30].rfind("29,", 0), 0u) << lines[30];

  AddRows(&*resumed, 30, 35);
  ASSERT_TRUE(resumed->Flush().ok());
  lines = Lines(path);
  ASSERT_EQ(lines.size(), 36u);
  for (size_t i = 1; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i].rfind(std::to_string(i - 1) + ",", 0), 0u) << lines[i];
  }
}

TEST_F(TrainingLogResumeTest, EpisodeLogResumeDropsAPartialLastRow) {
  const std::string path = dir_ + "/metrics.csv";
  {
    auto log = EpisodeLog::Open(path);
    ASSERT_TRUE(log.ok());
    AddRows(&*log, 0, 5);
  }
  {
    std::ofstream out(path, std::ios::app);
    out << "5,0,12,win";  // a crash mid-row
  }
  auto resumed = EpisodeLog::Resume(path, 5);
  ASSERT_TRUE(resumed.ok()) << resumed.status().message();
  EXPECT_EQ(Lines(path).size(), 6u);
  EXPECT_EQ(Lines(path).back().rfind("4,", 0), 0u);
}

TEST_F(TrainingLogResumeTest, EpisodeLogResumeFailsWhenRowsAreMissing) {
  const std::string path = dir_ + "/metrics.csv";
  {
    auto log = EpisodeLog::Open(path);
    ASSERT_TRUE(log.ok());
    AddRows(&*log, 0, 5);
  }
  auto resumed = EpisodeLog::Resume(path, 8);
  ASSERT_FALSE(resumed.ok());
  EXPECT_EQ(resumed.status().message(),
            "cannot resume " + path + ": it holds 5 complete rows, the checkpoint 8 episodes");
  EXPECT_EQ(Lines(path).size(), 6u);  // untouched
  auto missing = EpisodeLog::Resume(dir_ + "/none.csv", 0);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("No such file"), std::string::npos);
}

TEST_F(TrainingLogResumeTest, EpisodeLogWriteErrorsSurfaceInFlush) {
  auto log = EpisodeLog::Open("/dev/full");
  ASSERT_TRUE(log.ok());
  AddRows(&*log, 0, 3);
  const Status s = log->Flush();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "cannot write /dev/full: No space left on device");
  EXPECT_FALSE(log->status().ok());
}

config::RunConfig KeeperConfig() {
  auto cfg =
      config::BuildConfig("", config::TURN_ROUND,
                          {"schedule.validate_every_episodes=10", "schedule.validate_episodes=40"});
  EXPECT_TRUE(cfg.ok()) << cfg.status().message();
  return *cfg;
}

Mlp Actor(const config::RunConfig& cfg, float first_weight) {
  Rng rng(1);
  std::vector<int> hidden(cfg.agent().actor_hidden().begin(), cfg.agent().actor_hidden().end());
  Mlp net = Mlp::Make(2, hidden, Activation::kTanh, 1, Activation::kTanh, 64, rng);
  for (int i = 0; i < net.num_layers(); ++i) {
    net.mutable_layer(i).weight.setZero();
    net.mutable_layer(i).bias.setZero();
  }
  // first_weight 0.1: the proportional controller of best_policy_test.cc.
  net.mutable_layer(0).weight(0, 0) = first_weight;
  net.mutable_layer(1).weight(0, 0) = 1.0f;
  net.mutable_layer(2).weight(0, 0) = 427.0f;
  return net;
}

TEST_F(TrainingLogResumeTest, KeeperStateRoundTripsAndTheCsvKeepsRowsUpToTheCheckpoint) {
  const auto cfg = KeeperConfig();
  const std::string csv = dir_ + "/validation.csv";
  Mlp good = Actor(cfg, 0.1f), bad = Actor(cfg, 0.0f);
  model::KeeperStateProto state;
  BestPolicyKeeper original(cfg, csv);
  ASSERT_TRUE(original.MaybeValidate(10, &good, 100, 1.0));
  ASSERT_TRUE(original.MaybeValidate(20, &bad, 200, 2.0));
  state = original.ToProto();
  ASSERT_TRUE(original.MaybeValidate(30, &bad, 300, 3.0));  // after the "checkpoint"
  ASSERT_TRUE(original.Flush().ok());
  ASSERT_EQ(Lines(csv).size(), 4u);

  auto resumed = BestPolicyKeeper::Resume(cfg, csv, state, 25, bad);
  ASSERT_TRUE(resumed.ok()) << resumed.status().message();
  EXPECT_EQ(Lines(csv).size(), 3u);  // the header, episodes 10 and 20
  EXPECT_EQ(resumed->best_episode(), 10u);
  EXPECT_GT(resumed->best_win_rate(), 0.9);
  EXPECT_LT(resumed->last_win_rate(), 0.2);
  EXPECT_EQ(resumed->next_validation_episode(), 30u);
  EXPECT_DOUBLE_EQ(resumed->first_time_at_or_above(0.9), 1.0);
  ASSERT_TRUE(resumed->best().has_value());
  EXPECT_EQ(resumed->best()->FlatParams(), good.FlatParams());
  std::string source;
  EXPECT_EQ(resumed->ChoosePolicy(bad, &source).FlatParams(), good.FlatParams());
  EXPECT_NE(source.find("at episode 10"), std::string::npos) << source;
  EXPECT_EQ(resumed->ToProto().SerializeAsString(), state.SerializeAsString());

  EXPECT_FALSE(resumed->MaybeValidate(29, &bad, 0, 0.0));
  EXPECT_TRUE(resumed->MaybeValidate(30, &bad, 300, 3.0));
  ASSERT_TRUE(resumed->Flush().ok());
  const auto lines = Lines(csv);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[3].rfind("30,300,", 0), 0u) << lines[3];
}

TEST_F(TrainingLogResumeTest, KeeperResumeRejectsABestPolicyOfAnotherShape) {
  const auto cfg = KeeperConfig();
  Mlp good = Actor(cfg, 0.1f);
  BestPolicyKeeper original(cfg, "");
  ASSERT_TRUE(original.MaybeValidate(10, &good, 1, 1.0));
  Rng rng(2);
  Mlp other = Mlp::Make(2, {8}, Activation::kTanh, 1, Activation::kTanh, 64, rng);
  auto resumed = BestPolicyKeeper::Resume(cfg, "", original.ToProto(), 10, other);
  ASSERT_FALSE(resumed.ok());
  EXPECT_NE(resumed.status().message().find("another shape"), std::string::npos);
}

TEST_F(TrainingLogResumeTest, KeeperResumeRejectsAStateFromBeforeTheEpisodeCount) {
  const auto cfg = KeeperConfig();
  Mlp good = Actor(cfg, 0.1f);
  BestPolicyKeeper original(cfg, "");
  ASSERT_TRUE(original.MaybeValidate(10, &good, 1, 1.0));
  // next validation at 20, but the checkpoint claims 25 episodes
  EXPECT_FALSE(BestPolicyKeeper::Resume(cfg, "", original.ToProto(), 25, good).ok());
}

}  // namespace
}  // namespace airdrop
