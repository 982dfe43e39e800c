// A run survives being stopped or crashing: the in-process trainer resumed
// from its checkpoint (learner/learner_loop.h) finishes the budget with one
// metrics row per episode; a full disk fails naming the file and leaves the
// last checkpoint intact.
#include "learner/learner_loop.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/base/file_io.h"
#include "common/config/config.h"
#include "common/runtime/checkpoint_file.h"
#include "learner/local_trainer.h"
#include "tests/common/tmpfs_mount.h"

namespace airdrop {
namespace {

namespace fs = std::filesystem;

config::RunConfig SmallRun(config::Task task = config::TURN_ROUND, int episodes = 200) {
  auto cfg = config::BuildConfig(
      "", task,
      {"schedule.episodes=" + std::to_string(episodes), "schedule.log_every_episodes=10",
       "schedule.validate_episodes=20", "eval.episodes=50"});
  EXPECT_TRUE(cfg.ok()) << cfg.status().message();
  return *cfg;
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
  }
  return lines;
}

// Expects metrics.csv to hold the header and rows for episodes 0..n-1, in
// order, each once.
void ExpectEveryEpisodeOnce(const std::string& path, uint64_t n) {
  const auto lines = Lines(path);
  ASSERT_EQ(lines.size(), n + 1);
  for (uint64_t i = 0; i < n; ++i) {
    ASSERT_EQ(lines[i + 1].rfind(std::to_string(i) + ",", 0), 0u) << "row " << i + 1;
  }
}

// Trains in `dir` (resuming if asked) until `stop_at` episodes or the end.
StatusOr<RunSummary> Train(const config::RunConfig& cfg, const std::string& dir, bool resume,
                           uint64_t stop_at = 0) {
  auto trainer = LocalTrainer::Create(cfg, dir, resume);
  if (!trainer.ok()) {
    return trainer.status();
  }
  std::atomic<bool> stop{false};
  return trainer.value()->Run(
      [&](const Progress& p) {
        if (stop_at > 0 && p.episodes >= stop_at) {
          stop = true;
        }
      },
      &stop);
}

model::CheckpointProto ReadLearnerCheckpoint(const std::string& path) {
  model::CheckpointProto c;
  const Status s = ReadCheckpoint(path, "trainer", &c);
  EXPECT_TRUE(s.ok()) << s.message();
  return c;
}

class LearnerLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "learner_loop_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
  }
  void TearDown() override {
    mount_.Unmount();
    fs::remove_all(dir_);
  }
  std::string dir_;
  testing::TmpfsMount mount_;
};

TEST_F(LearnerLoopTest, AStoppedRunResumesAndFinishesWithEveryEpisodeOnce) {
  const auto cfg = SmallRun();
  auto first = Train(cfg, dir_, false, 100);
  ASSERT_TRUE(first.ok()) << first.status().message();
  EXPECT_EQ(first->episodes, 100u);
  EXPECT_EQ(ReadLearnerCheckpoint(dir_ + "/checkpoint.pb").episodes(), 100u);
  ExpectEveryEpisodeOnce(dir_ + "/metrics.csv", 100);

  auto trainer = LocalTrainer::Create(config::DefaultConfig(config::GUIDANCE), dir_, true);
  ASSERT_TRUE(trainer.ok()) << trainer.status().message();
  EXPECT_EQ(trainer.value()->config().task(), config::TURN_ROUND);  // the saved one
  EXPECT_EQ(trainer.value()->loop().episodes(), 100u);
  EXPECT_EQ(trainer.value()->loop().resumes(), 1u);
  EXPECT_EQ(trainer.value()->loop().updates(), first->learner_updates);
  auto second = trainer.value()->Run(nullptr);
  ASSERT_TRUE(second.ok()) << second.status().message();
  EXPECT_EQ(second->episodes, 200u);
  EXPECT_EQ(second->resumes, 1u);
  EXPECT_GT(second->learner_updates, first->learner_updates);
  ExpectEveryEpisodeOnce(dir_ + "/metrics.csv", 200);

  const model::CheckpointProto last = ReadLearnerCheckpoint(dir_ + "/checkpoint.pb");
  EXPECT_EQ(last.episodes(), 200u);
  EXPECT_EQ(last.resumes(), 1u);
  EXPECT_GE(last.wall_seconds(), first->wall_seconds);
  std::string report;
  ASSERT_TRUE(ReadFile(dir_ + "/report.json", &report).ok());
  EXPECT_NE(report.find("\"resumes\": 1,"), std::string::npos);
  model::PolicyProto policy;
  EXPECT_TRUE(ReadBinaryProto(dir_ + "/policy.pb", &policy).ok());
}

TEST_F(LearnerLoopTest, AfterACrashTheRunResumesFromThePreviousCheckpoint) {
  // Checkpoints every 20 episodes (0.1 of 200); stopped at 110, the last
  // checkpoint is corrupted as a crash could leave it: the resume falls back
  // to the one at 100 and redoes episodes 100..109.
  const auto cfg = SmallRun();
  ASSERT_TRUE(Train(cfg, dir_, false, 110).ok());
  const std::string path = dir_ + "/checkpoint.pb";
  ExpectEveryEpisodeOnce(dir_ + "/metrics.csv", 110);
  std::string bytes;
  ASSERT_TRUE(ReadFile(path, &bytes).ok());
  bytes[bytes.size() / 2] ^= 0x10;
  ASSERT_TRUE(WriteFileAtomic(path, bytes).ok());

  auto trainer = LocalTrainer::Create(cfg, dir_, true);
  ASSERT_TRUE(trainer.ok()) << trainer.status().message();
  EXPECT_EQ(trainer.value()->loop().resumed_from(), path + ".prev");
  EXPECT_EQ(trainer.value()->loop().episodes(), 100u);
  ExpectEveryEpisodeOnce(dir_ + "/metrics.csv", 100);
  auto summary = trainer.value()->Run(nullptr);
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  EXPECT_EQ(summary->episodes, 200u);
  ExpectEveryEpisodeOnce(dir_ + "/metrics.csv", 200);
  for (const auto& line : Lines(dir_ + "/validation.csv")) {
    EXPECT_EQ(line.find("110,"), std::string::npos);
  }
}

TEST_F(LearnerLoopTest, ResumingAFolderWithoutASavedConfigurationFails) {
  fs::create_directories(dir_);
  auto trainer = LocalTrainer::Create(SmallRun(), dir_, true);
  ASSERT_FALSE(trainer.ok());
  EXPECT_NE(trainer.status().message().find("config.txt is missing"), std::string::npos)
      << trainer.status().message();
}

TEST_F(LearnerLoopTest, ResumingWithoutACheckpointFailsNamingBothFiles) {
  const auto cfg = SmallRun();
  ASSERT_TRUE(LearnerLoop::Create(cfg, {dir_, false, "trainer"}).ok());  // config.txt only
  auto trainer = LocalTrainer::Create(cfg, dir_, true);
  ASSERT_FALSE(trainer.ok());
  const std::string& error = trainer.status().message();
  EXPECT_NE(error.find("checkpoint.pb: No such file"), std::string::npos) << error;
  EXPECT_NE(error.find("checkpoint.pb.prev: No such file"), std::string::npos) << error;
}

TEST_F(LearnerLoopTest, ACheckpointOfAnotherTaskIsRefused) {
  const std::string other = dir_ + "/guidance";
  ASSERT_TRUE(Train(SmallRun(config::GUIDANCE, 4), other, false).ok());
  ASSERT_TRUE(Train(SmallRun(), dir_, false, 20).ok());
  fs::copy_file(other + "/checkpoint.pb", dir_ + "/checkpoint.pb",
                fs::copy_options::overwrite_existing);
  auto trainer = LocalTrainer::Create(SmallRun(), dir_, true);
  ASSERT_FALSE(trainer.ok());
  EXPECT_NE(trainer.status().message().find("is a guidance checkpoint"), std::string::npos)
      << trainer.status().message();
}

TEST_F(LearnerLoopTest, CheckpointsFollowTheScheduleWithoutAFolderNothingIsDue) {
  auto cfg = SmallRun();
  auto in_memory = LearnerLoop::Create(cfg, {});
  ASSERT_TRUE(in_memory.ok());
  EXPECT_FALSE(in_memory.value()->CheckpointDue());
  cfg.mutable_schedule()->set_checkpoint_period_s(0);  // episodes only: every 20
  auto loop = LearnerLoop::Create(cfg, {dir_, false, "learner"});
  ASSERT_TRUE(loop.ok()) << loop.status().message();
  for (int i = 0; i < 19; ++i) {
    ASSERT_TRUE(loop.value()->AddEpisode(0, 10, Outcome::kTimeout, -1.0).ok());
    EXPECT_FALSE(loop.value()->CheckpointDue()) << i;
  }
  ASSERT_TRUE(loop.value()->AddEpisode(0, 10, Outcome::kWin, 1.0).ok());
  EXPECT_TRUE(loop.value()->CheckpointDue());
  ASSERT_TRUE(loop.value()->WriteCheckpoint().ok());
  EXPECT_FALSE(loop.value()->CheckpointDue());
  model::CheckpointProto c;
  ASSERT_TRUE(ReadCheckpoint(dir_ + "/checkpoint.pb", "learner", &c).ok());
  EXPECT_EQ(c.episodes(), 20u);
  EXPECT_EQ(c.wins(), 1u);
  EXPECT_EQ(c.env_steps(), 200u);
}

TEST_F(LearnerLoopTest, ADiskFullFailsNamingTheFileAndKeepsTheCheckpoint) {
  if (const std::string why = mount_.Mount(dir_, 4 << 20); !why.empty()) {
    GTEST_SKIP() << why;
  }
  const auto cfg = SmallRun();
  ASSERT_TRUE(Train(cfg, dir_, false, 40).ok());
  std::string before;
  ASSERT_TRUE(ReadFile(dir_ + "/checkpoint.pb", &before).ok());
  mount_.Fill();

  auto resumed = Train(cfg, dir_, true);
  ASSERT_FALSE(resumed.ok());
  const std::string& error = resumed.status().message();
  EXPECT_NE(error.find("cannot write " + dir_ + "/"), std::string::npos) << error;
  EXPECT_NE(error.find(": No space left on device"), std::string::npos) << error;
  std::string after;
  ASSERT_TRUE(ReadFile(dir_ + "/checkpoint.pb", &after).ok());
  EXPECT_EQ(after, before);
  EXPECT_EQ(ReadLearnerCheckpoint(dir_ + "/checkpoint.pb").episodes(), 40u);
  std::string metrics;
  ASSERT_TRUE(ReadFile(dir_ + "/metrics.csv", &metrics).ok());
  EXPECT_EQ(metrics.back(), '\n');

  auto fresh = Train(cfg, dir_ + "/fresh", false);
  ASSERT_FALSE(fresh.ok());
  EXPECT_NE(fresh.status().message().find("No space left on device"), std::string::npos)
      << fresh.status().message();
}

}  // namespace
}  // namespace airdrop
