// report.json's one writer (learner/run_artifacts.h): an in-process run's
// report and a cluster run's (its processes' exit summaries added up) are
// JSON with the fields the tests and the deploy scripts read, and the
// cluster's accounting keeps its layout.
#include "learner/run_artifacts.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "common/base/file_io.h"
#include "common/config/config.h"
#include "common/runtime/process_summary.h"

namespace airdrop {
namespace {

namespace fs = std::filesystem;
using google::protobuf::Struct;
using google::protobuf::Value;

const Value* Find(const Struct& s, const std::string& dotted) {
  const Struct* at = &s;
  const Value* value = nullptr;
  for (size_t begin = 0;;) {
    const size_t dot = dotted.find('.', begin);
    const auto it = at->fields().find(dotted.substr(begin, dot - begin));
    if (it == at->fields().end()) return nullptr;
    value = &it->second;
    if (dot == std::string::npos) return value;
    if (!value->has_struct_value()) return nullptr;
    at = &value->struct_value();
    begin = dot + 1;
  }
}

double Number(const Struct& s, const std::string& dotted) {
  const Value* v = Find(s, dotted);
  return v != nullptr && v->has_number_value() ? v->number_value() : NAN;
}

class RunArtifactsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "run_artifacts_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    cfg_ = config::DefaultConfig(config::GUIDANCE);
    eval_.episodes = 20;
    eval_.wins = 19;
    eval_.win_rate = 0.95;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string ReportText() const {
    std::string text;
    EXPECT_TRUE(ReadFile(dir_ + "/report.json", &text).ok());
    return text;
  }
  Struct Report() const {
    Struct report;
    const auto parsed = google::protobuf::util::JsonStringToMessage(ReportText(), &report);
    EXPECT_TRUE(parsed.ok()) << parsed.ToString() << "\n" << ReportText();
    return report;
  }
  void WriteSummary(model::ProcessSummary summary) const {
    ASSERT_TRUE(WriteSummaryJson(dir_ + "/" + SummaryFileName(summary), summary).ok());
  }
  // A learner resumed twice, a replay restarted once, actor-0 that stopped
  // normally, actor-1 that left to rejoin and came back, and actor-2 killed
  // before it wrote a summary (the replay saw 700 of its transitions).
  void WriteClusterSummaries(uint64_t replay_resumes) const {
    model::ProcessSummary learner;
    learner.set_process("learner");
    learner.set_role("learner");
    learner.set_wall_seconds(20.5);
    learner.set_env_steps(123456);
    learner.set_episodes(400);
    learner.set_learner_updates(9876);
    learner.set_train_win_rate(0.8125);
    learner.set_resumes(2);
    learner.set_cpu_user_seconds(10.25);
    learner.set_cpu_system_seconds(1.5);
    learner.set_update_seconds(7.125);
    (*learner.mutable_ignored_by_reason())["weights: foreign run"] = 3;
    WriteSummary(learner);
    model::ProcessSummary replay;
    replay.set_process("replay");
    replay.set_role("replay");
    replay.set_transitions_received(5000);
    replay.set_transitions_dropped(20);
    (*replay.mutable_dropped_by_reason())["gap \"x\""] = 20;
    (*replay.mutable_seen_by_incarnation())["actor-0/00000000000000aa"] = 3000;
    (*replay.mutable_seen_by_incarnation())["actor-1/00000000000000bb"] = 1500;
    (*replay.mutable_seen_by_incarnation())["actor-2/00000000000000cc"] = 700;
    replay.set_resumes(replay_resumes);
    replay.set_cpu_user_seconds(3.0);
    replay.set_cpu_system_seconds(0.5);
    (*replay.mutable_rejected_by_reason())["transitions: too big"] = 4;
    WriteSummary(replay);
    model::ProcessSummary actor;
    actor.set_role("actor");
    actor.set_process("actor-0");
    actor.set_incarnation(0xaa);
    actor.set_transitions_sent(3000);
    actor.set_cpu_user_seconds(4.0);
    actor.set_cpu_system_seconds(0.25);
    WriteSummary(actor);
    actor.Clear();
    actor.set_role("actor");
    actor.set_process("actor-1");
    actor.set_incarnation(0xbb);
    actor.set_transitions_sent(1800);
    actor.set_exit_reason("rejoin");
    actor.set_cpu_user_seconds(2.0);
    WriteSummary(actor);
    actor.set_incarnation(0xdd);
    actor.set_transitions_sent(100);
    actor.clear_exit_reason();
    actor.set_cpu_user_seconds(0.5);
    WriteSummary(actor);
  }
  Status WriteClusterReport() const {
    const ClusterRun run{33.25, {{"replay", 0}, {"learner", 1}, {"actor-1", 2}}};
    return RunArtifacts(dir_).WriteClusterReport(cfg_, eval_, "final", run);
  }

  std::string dir_;
  config::RunConfig cfg_;
  EvalResult eval_;
};

TEST_F(RunArtifactsTest, InProcessReportCarriesTheRunAndItsConfiguration) {
  RunSummary summary;
  summary.replay = "per";
  summary.episodes = 600;
  summary.env_steps = 70000;
  summary.learner_updates = 1100;
  summary.wall_seconds = 12.5;
  summary.train_win_rate = 0.5;
  summary.eval = eval_;
  summary.policy_source = "best validation 0.9600 at episode 400";
  summary.transitions = {70000, 70000, 0};
  summary.resumes = 1;
  ASSERT_TRUE(RunArtifacts(dir_).WriteReport(cfg_, summary).ok());
  const Struct report = Report();
  ASSERT_NE(Find(report, "task"), nullptr);
  EXPECT_EQ(Find(report, "task")->string_value(), "guidance");
  EXPECT_EQ(Find(report, "replay")->string_value(), "per");
  EXPECT_EQ(Find(report, "policy")->string_value(), summary.policy_source);
  EXPECT_EQ(Number(report, "actors"), 1);
  EXPECT_EQ(Number(report, "seed"), static_cast<double>(cfg_.seed()));
  EXPECT_EQ(Number(report, "episodes"), 600);
  EXPECT_EQ(Number(report, "env_steps"), 70000);
  EXPECT_EQ(Number(report, "learner_updates"), 1100);
  EXPECT_EQ(Number(report, "wall_seconds"), 12.5);
  EXPECT_EQ(Number(report, "train_win_rate"), 0.5);
  EXPECT_EQ(Number(report, "eval.episodes"), 20);
  EXPECT_EQ(Number(report, "eval.wins"), 19);
  EXPECT_EQ(Number(report, "eval.win_rate"), 0.95);
  EXPECT_NE(Find(report, "eval.ci95"), nullptr);
  EXPECT_EQ(Number(report, "transitions.sent"), 70000);
  EXPECT_EQ(Number(report, "transitions.received"), 70000);
  EXPECT_EQ(Number(report, "transitions.dropped"), 0);
  EXPECT_EQ(Number(report, "resumes"), 1);
  EXPECT_EQ(Find(report, "config.task")->string_value(), "GUIDANCE");
  EXPECT_EQ(Number(report, "config.schedule.episodes"), cfg_.schedule().episodes());
  EXPECT_EQ(Find(report, "dropped_by_reason"), nullptr) << "a cluster field in an in-process run";
}

TEST_F(RunArtifactsTest, ClusterReportAddsUpEveryProcessSummary) {
  WriteClusterSummaries(/*replay_resumes=*/1);
  ASSERT_TRUE(WriteClusterReport().ok());
  const Struct report = Report();
  EXPECT_EQ(Number(report, "actors"), 2) << "actor-0 and actor-1 wrote summaries";
  EXPECT_EQ(Number(report, "episodes"), 400);
  EXPECT_EQ(Number(report, "env_steps"), 123456);
  EXPECT_EQ(Number(report, "learner_updates"), 9876);
  EXPECT_EQ(Number(report, "wall_seconds"), 33.25) << "the supervisor's wall time";
  EXPECT_EQ(Find(report, "policy")->string_value(), "final");
  EXPECT_EQ(Number(report, "eval.wins"), 19);
  // Sent: 3000 + 1800 + 100 from summaries, 700 seen of the killed actor-2.
  EXPECT_EQ(Number(report, "transitions.sent"), 5600);
  EXPECT_EQ(Number(report, "transitions.received"), 5000);
  // 20 by the replay, 300 of actor-1's first life in flight when it left,
  // 100 of its second life lost with the replay's restart.
  EXPECT_EQ(Number(report, "transitions.dropped"), 420);
  EXPECT_EQ(Number(report, "dropped_by_reason.in flight when a paused actor left to rejoin"), 300);
  EXPECT_EQ(Number(report, "dropped_by_reason.lost with a replay restart"), 100);
  EXPECT_EQ(Number(report, "dropped_by_reason.gap \"x\""), 20);
  EXPECT_FALSE(Find(report, "transitions_accounted")->bool_value()) << "5000 + 420 != 5600";
  EXPECT_EQ(Number(report, "actor_incarnations"), 4);
  EXPECT_EQ(Number(report, "killed_actor_incarnations"), 1);
  EXPECT_EQ(Number(report, "transitions_unaccounted"), 0);
  EXPECT_EQ(Number(report, "resumes"), 2);
  EXPECT_EQ(Number(report, "replay_resumes"), 1);
  EXPECT_EQ(Number(report, "restarts.learner"), 1);
  EXPECT_EQ(Number(report, "restarts.actor-1"), 2);
  EXPECT_EQ(Number(report, "ignored_samples"), 3);
  EXPECT_EQ(Number(report, "ignored_by_reason.learner: weights: foreign run"), 3);
  EXPECT_EQ(Number(report, "rejected_samples"), 4);
  EXPECT_EQ(Number(report, "rejected_by_reason.replay: transitions: too big"), 4);
  EXPECT_EQ(Number(report, "cpu_seconds.actor"), 6.75);
  EXPECT_EQ(Number(report, "cpu_seconds.learner"), 11.75);
  EXPECT_EQ(Number(report, "learner_update_seconds"), 7.125);
  EXPECT_NEAR(Number(report, "learner_utilisation"), 7.125 / 20.5, 1e-6)
      << "over the learner's own wall time";
  EXPECT_EQ(Find(report, "config.task")->string_value(), "GUIDANCE");
}

TEST_F(RunArtifactsTest, TransitionsNoReplayRestartExplainsStayUnaccounted) {
  WriteClusterSummaries(/*replay_resumes=*/0);
  ASSERT_TRUE(WriteClusterReport().ok());
  const Struct report = Report();
  EXPECT_EQ(Number(report, "transitions.dropped"), 320);
  EXPECT_EQ(Number(report, "transitions_unaccounted"), 100);
  EXPECT_EQ(Find(report, "dropped_by_reason.lost with a replay restart"), nullptr);
}

// The scripts and people read the report too: its lines stay as they were.
TEST_F(RunArtifactsTest, ClusterAccountingKeepsItsLines) {
  WriteClusterSummaries(/*replay_resumes=*/1);
  ASSERT_TRUE(WriteClusterReport().ok());
  const std::string text = ReportText();
  EXPECT_EQ(
      text.rfind("{\n  \"task\": \"guidance\",\n  \"replay\": \"per\",\n  \"actors\": 2,\n", 0), 0u)
      << text;
  const std::string accounting =
      "  \"transitions\": {\"sent\": 5600, \"received\": 5000, \"dropped\": 420},\n"
      "  \"dropped_by_reason\": {\"gap \\\"x\\\"\": 20, \"in flight when a paused actor left to "
      "rejoin\": 300, \"lost with a replay restart\": 100}, \"transitions_accounted\": false,\n"
      "  \"actor_incarnations\": 4, \"killed_actor_incarnations\": 1, "
      "\"transitions_unaccounted\": 0,\n"
      "  \"resumes\": 2, \"replay_resumes\": 1, \"restarts\": {\"replay\": 0, \"learner\": 1, "
      "\"actor-1\": 2},\n"
      "  \"ignored_samples\": 3, \"ignored_by_reason\": {\"learner: weights: foreign run\": 3},\n"
      "  \"rejected_samples\": 4, \"rejected_by_reason\": {\"replay: transitions: too big\": 4},\n"
      "  \"cpu_seconds\": {\"actor\": 6.75, \"learner\": 11.75, \"replay\": 3.5},\n"
      "  \"learner_update_seconds\": 7.125, \"learner_utilisation\": 0.347561,\n"
      "  \"config\": " +
      config::ToJson(cfg_) + "\n}\n";
  ASSERT_GE(text.size(), accounting.size());
  EXPECT_EQ(text.substr(text.size() - accounting.size()), accounting);
}

TEST_F(RunArtifactsTest, ClusterReportNamesAnUnreadableSummary) {
  ASSERT_TRUE(WriteFileAtomic(dir_ + "/replay.json", "{not json").ok());
  const Status s = WriteClusterReport();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("replay.json"), std::string::npos) << s.message();
  EXPECT_FALSE(FileExists(dir_ + "/report.json"));
}

}  // namespace
}  // namespace airdrop
