// Multi-process integration tests of the airdrop cluster: airdrop-replay,
// airdrop-learner, airdrop-actor (and airdrop-eval, airdrop-spy) as separate
// processes over Fast DDS, either launched by deploy/run_local.sh or by hand,
// with the test process itself acting as a fake peer where a test needs to
// control what goes on the wire.
//
// Every test has its own DDS domain (DomainLease) and temporary folder (kept
// and printed when the test fails), and every process it starts is stopped on
// every exit path (Child's destructor: SIGTERM, then SIGKILL, to the whole
// process group). TearDown runs `fastdds shm clean`.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "common/config/config.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "learner/ddpg.h"
#include "tests/cluster/cluster_util.h"

namespace airdrop::cluster_test {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------
// Shared helpers

// The last `lines` lines of every file in DIR/logs (and DIR itself), for
// failure messages.
std::string LogTails(const std::string& dir, int lines = 8) {
  std::ostringstream o;
  std::error_code ec;
  for (const std::string& sub : {dir + "/logs", dir}) {
    for (const auto& entry : std::filesystem::directory_iterator(sub, ec)) {
      if (!entry.is_regular_file()) continue;
      const std::string name = entry.path().filename().string();
      if (name.size() > 4 && (name.ends_with(".csv") || name.ends_with(".pb"))) continue;
      std::vector<std::string> kept;
      std::istringstream text(ReadFile(entry.path().string()));
      for (std::string line; std::getline(text, line);) {
        kept.push_back(line);
        if (static_cast<int>(kept.size()) > lines) kept.erase(kept.begin());
      }
      o << "---- " << entry.path().string() << "\n";
      for (const std::string& line : kept) o << line << "\n";
    }
  }
  return o.str();
}

size_t CountLines(const std::string& text) {
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

class ClusterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = std::make_unique<TempDir>(name);
  }

  void TearDown() override {
    if (HasFailure()) dir_->keep();
    CleanSharedMemory();
  }

  std::string Path(const std::string& child) const { return *dir_ / child; }

  // run_local.sh into this test's folder (cluster_util.h RunLocal).
  SpawnOptions RunLocal(const std::vector<std::string>& args, const std::string& tag) const {
    return cluster_test::RunLocal(args, *dir_, tag, Figures::kDrawn);
  }

  // One of the cluster's executables started by hand on `domain`.
  SpawnOptions Process(const std::string& exe, const std::vector<std::string>& args,
                       const std::string& tag) const {
    SpawnOptions o;
    o.argv = {exe};
    o.argv.insert(o.argv.end(), args.begin(), args.end());
    o.stdout_path = Path(tag + ".log");
    o.stderr_path = "";
    return o;
  }

  // airdrop-replay alone on `domain` for turn_round, writing into `out`
  // (created here); the test process plays the actors. The rate limiter's
  // tolerance is the Step 5 default's (2 batches), which the tests count on.
  SpawnOptions TurnRoundReplay(const DomainLease& domain, const std::string& out) const {
    std::filesystem::create_directories(out);
    return Process(Paths::Replay(),
                   {"--domain", domain.str(), "--qos", Paths::QosFile(), "--out", out, "--task",
                    "turn_round", "--set", "replay.samples_per_insert_tolerance=64"},
                   "replay");
  }

  struct BurstRun {
    bool learner_finished = false;
    std::string diagnostics;
  };
  // Starts replay + learner + `actors` actors by hand on `domain` (turn_round,
  // 400 episodes, 64 envs per actor, actors publishing 512 transitions per
  // message), waits up to `budget` for the learner, stops whatever is left,
  // and runs airdrop-eval --run-dir to write report.json.
  BurstRun RunBurstCluster(const std::string& out, int domain, int actors,
                           const std::vector<std::string>& extra_sets, std::chrono::seconds budget);

  std::unique_ptr<TempDir> dir_;
};

ClusterTest::BurstRun ClusterTest::RunBurstCluster(const std::string& out, int domain, int actors,
                                                   const std::vector<std::string>& extra_sets,
                                                   std::chrono::seconds budget) {
  BurstRun result;
  std::filesystem::create_directories(out);
  std::vector<std::string> common = {"--domain",   std::to_string(domain),
                                     "--qos",      Paths::QosFile(),
                                     "--out",      out,
                                     "--task",     "turn_round",
                                     "--episodes", "400",
                                     "--set",      "schedule.envs_per_actor=64"};
  for (const std::string& s : extra_sets) {
    common.push_back("--set");
    common.push_back(s);
  }
  Child replay(Process(Paths::Replay(), common, "replay"));
  Child learner(Process(Paths::Learner(), common, "learner"));
  std::vector<std::unique_ptr<Child>> actor_children;
  for (int i = 0; i < actors; ++i) {
    std::vector<std::string> args = common;
    args.insert(args.end(), {"--index", std::to_string(i), "--publish-batch", "512"});
    actor_children.push_back(
        std::make_unique<Child>(Process(Paths::Actor(), args, "actor-" + std::to_string(i))));
  }
  const auto learner_code = learner.Wait(budget);
  result.learner_finished = learner_code.has_value() && *learner_code == 0;
  if (!learner_code) {
    result.diagnostics = "learner did not reach the episode budget in " +
                         std::to_string(budget.count()) + " s; its last lines:\n" +
                         learner.Output();
    // Stop the way an operator would: the learner first (it publishes
    // Control stop and writes its files), then whatever is left.
    learner.Signal(SIGTERM);
    learner.Wait(seconds(10));
  } else if (*learner_code != 0) {
    result.diagnostics = "learner exit " + std::to_string(*learner_code) + ":\n" + learner.Output();
  }
  for (auto& a : actor_children) {
    if (!a->Wait(seconds(15))) a->Signal(SIGTERM);
    a->Wait(seconds(15));
  }
  if (!replay.Wait(seconds(25))) {
    replay.Signal(SIGTERM);
    replay.Wait(seconds(25));
  }
  if (FileExists(out + "/policy.pb")) {
    RunToCompletion(
        Process(Paths::Eval(),
                {"--policy", out + "/policy.pb", "--run-dir", out, "--eval-episodes", "50"},
                "eval"),
        seconds(60));
  }
  return result;
}

// The report's transition accounting and its consistency with the summaries.
void ExpectLosslessReport(const google::protobuf::Struct& report, const std::string& context) {
  const double sent = Number(report, "transitions.sent");
  const double received = Number(report, "transitions.received");
  const double dropped = Number(report, "transitions.dropped");
  EXPECT_GT(sent, 0) << context;
  EXPECT_EQ(sent, received + dropped) << context;
  EXPECT_EQ(dropped, 0) << context;
  const google::protobuf::Value* accounted = Find(report, "transitions_accounted");
  ASSERT_NE(accounted, nullptr) << context;
  EXPECT_TRUE(accounted->bool_value()) << context;
}

// The exit summary file of actor `index`'s one incarnation in `dir`:
// DIR/actor-<index>.<incarnation hex>.json ("" when there is none).
std::string ActorSummaryPath(const std::string& dir, int index) {
  const std::string prefix = "actor-" + std::to_string(index) + ".";
  std::string found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && entry.path().extension() == ".json") {
      found = entry.path().string();
    }
  }
  return found;
}

// Sum of transitions_sent over DIR/actor-*.json.
uint64_t ActorsSent(const std::string& dir, int actors) {
  uint64_t sent = 0;
  for (int i = 0; i < actors; ++i) {
    sent += ReadSummary(ActorSummaryPath(dir, static_cast<int>(i))).transitions_sent();
  }
  return sent;
}

// ---------------------------------------------------------------------------
// 1. The launcher end to end.

TEST_F(ClusterTest, ShortClusterRunEndToEnd) {
  DomainLease domain;
  const std::string out = Path("run");
  const RunResult r = RunToCompletion(
      RunLocal({"--task", "turn_round", "--actors", "2", "--episodes", "400", "--domain",
                domain.str(), "--out", out, "--set", "eval.episodes=200"},
               "run_local"),
      seconds(120));
  ASSERT_TRUE(r.exit_code.has_value()) << "run_local.sh did not finish in 120 s\n" << LogTails(out);
  ASSERT_EQ(*r.exit_code, 0) << r.output << r.errors << LogTails(out);
  ASSERT_TRUE(FileExists(out + "/report.json")) << r.output;
  const google::protobuf::Struct report = ReadJson(out + "/report.json");

  ASSERT_NE(Find(report, "task"), nullptr);
  EXPECT_EQ(Find(report, "task")->string_value(), "turn_round");
  ASSERT_NE(Find(report, "replay"), nullptr);
  EXPECT_EQ(Find(report, "replay")->string_value(), "per");
  EXPECT_EQ(Number(report, "actors"), 2);
  EXPECT_EQ(Number(report, "seed"), 1);
  EXPECT_EQ(Number(report, "episodes"), 400);
  EXPECT_GT(Number(report, "env_steps"), 0);
  EXPECT_GT(Number(report, "learner_updates"), 0);
  EXPECT_GT(Number(report, "wall_seconds"), 0);
  // Every episode reported to the learner came from transitions the actors sent.
  EXPECT_LE(Number(report, "env_steps"), Number(report, "transitions.sent"));

  EXPECT_EQ(Number(report, "eval.episodes"), 200);
  const double wins = Number(report, "eval.wins");
  const double win_rate = Number(report, "eval.win_rate");
  EXPECT_GE(wins, 0);
  EXPECT_LE(wins, 200);
  EXPECT_NEAR(win_rate, wins / 200, 1e-5);
  const google::protobuf::Value* ci = Find(report, "eval.ci95");
  ASSERT_NE(ci, nullptr) << "no eval.ci95";
  ASSERT_TRUE(ci->has_list_value());
  ASSERT_EQ(ci->list_value().values_size(), 2);
  EXPECT_LE(ci->list_value().values(0).number_value(), win_rate);
  EXPECT_GE(ci->list_value().values(1).number_value(), win_rate);

  ExpectLosslessReport(report, LogTails(out));
  EXPECT_EQ(Number(report, "transitions.sent"), static_cast<double>(ActorsSent(out, 2)));

  // One metrics row per episode, plus the header.
  ASSERT_TRUE(FileExists(out + "/metrics.csv"));
  EXPECT_EQ(CountLines(ReadFile(out + "/metrics.csv")), 401u);
  EXPECT_GT(FileSize(out + "/checkpoint.pb"), 0u);
  EXPECT_GT(FileSize(out + "/policy.pb"), 0u);
  std::printf("[cluster] run_local 2 actors 400 episodes: %.1f s\n", r.seconds);
}

// The drop task (spec §6) on the cluster: the actors fly in wind with the
// planner's progress reward, the replay accepts the 7-row observations and
// their bounds, and the report has the win rate by wind band. Plumbing
// only, kept short for the sanitizer presets (the planner's reward costs
// each step about 40 us, far more under ASan): episodes of at most 300
// steps, 40 of them, 60 test episodes. With drop's action repeat of 4 they
// make about 3700 transitions, fewer than the two actors' flow-control
// windows of 32 batches of 64 hold in flight (actor_app.cc), so the actors
// could finish the episode budget before the learner's first batch and
// the run would end untrained; a batch of 16 makes the windows 4x smaller
// and the replay's rate limiter holds the actors back as in a full run.
TEST_F(ClusterTest, DropRunsOnTheClusterWithWindBands) {
  DomainLease domain;
  const std::string out = Path("run");
  const RunResult r =
      RunToCompletion(RunLocal({"--task", "drop", "--actors", "2", "--episodes", "40", "--domain",
                                domain.str(), "--out", out, "--set", "env.max_steps=300", "--set",
                                "eval.episodes=60", "--set", "replay.batch_size=16"},
                               "run_local"),
                      seconds(180));
  ASSERT_TRUE(r.exit_code.has_value()) << "run_local.sh did not finish in 180 s\n" << LogTails(out);
  ASSERT_EQ(*r.exit_code, 0) << r.output << r.errors << LogTails(out);
  const google::protobuf::Struct report = ReadJson(out + "/report.json");
  ASSERT_NE(Find(report, "task"), nullptr);
  EXPECT_EQ(Find(report, "task")->string_value(), "drop");
  EXPECT_EQ(Number(report, "episodes"), 40);
  EXPECT_GT(Number(report, "learner_updates"), 0);
  ExpectLosslessReport(report, LogTails(out));
  EXPECT_EQ(Number(report, "rejected_samples"), 0);

  const google::protobuf::Value* bands = Find(report, "eval.wind_bands");
  ASSERT_NE(bands, nullptr) << "no eval.wind_bands";
  ASSERT_TRUE(bands->has_list_value());
  ASSERT_EQ(bands->list_value().values_size(), 3);  // 0-5, 5-10, 10-15 m/s
  double episodes = 0, wins = 0;
  for (int k = 0; k < 3; ++k) {
    const google::protobuf::Struct& band = bands->list_value().values(k).struct_value();
    EXPECT_EQ(band.fields().at("lo_mps").number_value(), 5.0 * k);
    EXPECT_EQ(band.fields().at("hi_mps").number_value(), 5.0 * (k + 1));
    episodes += band.fields().at("episodes").number_value();
    wins += band.fields().at("wins").number_value();
  }
  EXPECT_EQ(episodes, 60);  // every episode in one band
  EXPECT_EQ(wins, Number(report, "eval.wins"));
  std::printf("[cluster] run_local drop 2 actors 40 episodes: %.1f s\n", r.seconds);

  // Trained holding its action for 4 steps, the policy is tested deciding
  // every step (eval.action_repeat 1), or as trained with
  // eval.action_repeat=0: its trace's action then changes only after the
  // steps 0, 4, 8, ... at which it decides.
  for (const bool as_trained : {false, true}) {
    const std::string csv = Path(as_trained ? "as_trained.csv" : "every_step.csv");
    std::vector<std::string> args = {
        "--policy", out + "/policy.pb", "--eval-episodes", "4", "--traces", "4", "--trace-csv", csv,
        "--set",    "env.max_steps=300"};
    if (as_trained) args.insert(args.end(), {"--set", "eval.action_repeat=0"});
    const RunResult e = RunToCompletion(Process(Paths::Eval(), args, "eval"), seconds(60));
    ASSERT_EQ(e.exit_code, std::optional<int>(0)) << e.errors;
    std::istringstream lines(ReadFile(csv));
    std::string line, previous_episode, previous_action;
    std::getline(lines, line);  // header: episode,step,x,z,psi_deg,ns,target_x,target_z,action,...
    int at_decisions = 0, inside_blocks = 0;
    while (std::getline(lines, line)) {
      std::vector<std::string> cells;
      std::istringstream row(line);
      for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
      ASSERT_GT(cells.size(), 8u) << line;
      const int step = std::stoi(cells[1]);
      // The action of row `step` was decided in the state of step - 1.
      if (cells[0] == previous_episode && step >= 2 && cells[8] != previous_action) {
        ((step - 1) % 4 == 0 ? at_decisions : inside_blocks) += 1;
      }
      previous_episode = cells[0];
      previous_action = cells[8];
    }
    EXPECT_GT(at_decisions, 0) << csv;
    if (as_trained) {
      EXPECT_EQ(inside_blocks, 0) << csv;
    } else {
      EXPECT_GT(inside_blocks, 0) << csv;
    }
  }
}

// Drop's default holds the learned agent's action for 4 steps
// (agent.action_repeat); airdrop-eval's baselines decide every step
// whatever the task's default (BaselineParams, whose effect on the
// evaluation drop_planner_test checks), and the echoed configuration says
// so.
TEST_F(ClusterTest, DropBaselinesDecideEveryStepWhateverTheTasksActionRepeat) {
  SpawnOptions o =
      Process(Paths::Eval(), {"--task", "drop", "--baseline", "dubins", "--check-config"}, "eval");
  o.stderr_path = Path("eval.err");
  const RunResult r = RunToCompletion(o, seconds(60));
  ASSERT_EQ(r.exit_code, std::optional<int>(0)) << r.errors;
  EXPECT_NE(r.output.find("action_repeat: 1\n"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("action_repeat: 4"), std::string::npos) << r.output;
}

// ---------------------------------------------------------------------------
// 2. Several actor counts: the rate limiter holds about one sample per insert.

class SeveralActorCounts : public ClusterTest, public ::testing::WithParamInterface<int> {};

// And the run learns: turn round's full budget with the default
// configuration reaches 98.6 % on every seed of the README's tables; the
// bound, 90 % on 200 evaluation episodes, leaves room for the evaluation's
// noise (Wilson interval about +-2 %) and for the scheduling of a slower
// build (the sanitizer presets) without admitting an untrained policy
// (under 50 %: README, "reward mode paper").
TEST_P(SeveralActorCounts, LearnsTurnRoundAtTheTargetRatio) {
  const int actors = GetParam();
  DomainLease domain(actors);
  const std::string out = Path("run");
  const RunResult r = RunToCompletion(
      RunLocal({"--task", "turn_round", "--actors", std::to_string(actors), "--domain",
                domain.str(), "--out", out, "--set", "eval.episodes=200"},
               "run_local"),
      seconds(150));
  ASSERT_TRUE(r.exit_code.has_value()) << "run_local.sh did not finish\n" << LogTails(out);
  ASSERT_EQ(*r.exit_code, 0) << r.output << r.errors << LogTails(out);
  const google::protobuf::Struct report = ReadJson(out + "/report.json");
  EXPECT_EQ(Number(report, "actors"), actors);
  EXPECT_EQ(Number(report, "episodes"), 1000);  // turn_round's budget
  ExpectLosslessReport(report, LogTails(out));
  EXPECT_EQ(Number(report, "transitions.sent"), static_cast<double>(ActorsSent(out, actors)));

  const double received = Number(report, "transitions.received");
  const double updates = Number(report, "learner_updates");
  constexpr double kLearnEvery = 32;  // turn_round's K (and k): one sample per insert
  const double ratio = updates / (received / kLearnEvery);
  EXPECT_GE(ratio, 0.9) << "updates " << updates << " received " << received;
  EXPECT_LE(ratio, 1.05) << "updates " << updates << " received " << received;
  const double win_rate = Number(report, "eval.win_rate");
  EXPECT_EQ(Number(report, "eval.episodes"), 200);
  EXPECT_GE(win_rate, 0.90) << "the cluster did not learn turn round\n" << LogTails(out);
  std::printf(
      "[cluster] %d actors: %.1f s, updates %.0f, received %.0f, ratio %.3f, win rate %.3f\n",
      actors, r.seconds, updates, received, ratio, win_rate);
}

INSTANTIATE_TEST_SUITE_P(Actors, SeveralActorCounts, ::testing::Values(1, 3, 4));

// ---------------------------------------------------------------------------
// 3. Weights reach every actor, with rising versions. (Seen failing in 5 of 6
// runs at efc82dd: one actor of three often receives no weights at all
// during the whole run; the latest_state data_reader profile's
// resource_limits max_samples = 1 is the suspect - with 8, 0 of 8 runs failed.)

TEST_F(ClusterTest, WeightsReachEveryActor) {
  DomainLease domain;
  const std::string out = Path("run");
  const RunResult r = RunToCompletion(
      RunLocal({"--task", "turn_round", "--actors", "3", "--episodes", "600", "--domain",
                domain.str(), "--out", out, "--set", "eval.episodes=100"},
               "run_local"),
      seconds(120));
  ASSERT_TRUE(r.exit_code.has_value()) << LogTails(out);
  ASSERT_EQ(*r.exit_code, 0) << r.output << r.errors << LogTails(out);
  const model::ProcessSummary learner = ReadSummary(out + "/learner.json");
  const double updates = static_cast<double>(learner.learner_updates());
  ASSERT_GT(updates, 100);
  for (int i = 0; i < 3; ++i) {
    const model::ProcessSummary a = ReadSummary(ActorSummaryPath(out, static_cast<int>(i)));
    SCOPED_TRACE(a.process());
    EXPECT_EQ(a.process(), "actor-" + std::to_string(i));
    EXPECT_GT(a.weight_updates_applied(), 0u);
    EXPECT_GT(a.weight_version_last(), a.weight_version_first());
    EXPECT_EQ(a.weights_rejected(), 0u);
    EXPECT_NEAR(static_cast<double>(a.weight_version_last()), updates, 0.1 * updates)
        << "learner updates " << updates;
  }
}

// ---------------------------------------------------------------------------
// 4. Bursts of transitions: processes started by hand, each actor running 64
// environments and publishing 512 transitions per message.

TEST_F(ClusterTest, LosslessUnderBurst) {
  DomainLease domain;
  const std::string out = Path("run");
  const BurstRun run = RunBurstCluster(out, domain.id(), 3, {}, seconds(30));
  // With the default limiter window (tolerance 2 * batch = 64 samples), a
  // 512-transition insert can never be admitted once the table is warm:
  // RateLimiter's own liveness rule 2 * error_buffer >= n * spi + m is
  // 128 >= 512 + 32, false. The cluster then stalls; and when it is stopped,
  // the replay's drain ends at once (see
  // ReplayDrainsEverythingAcceptedAfterLongBackPressure), so the accounting
  // fails too.
  EXPECT_TRUE(run.learner_finished) << run.diagnostics << LogTails(Path(""));
  ASSERT_TRUE(FileExists(out + "/report.json")) << LogTails(Path(""));
  const google::protobuf::Struct report = ReadJson(out + "/report.json");
  EXPECT_EQ(Number(report, "actors"), 3);
  EXPECT_EQ(Number(report, "episodes"), 400);
  ExpectLosslessReport(report, LogTails(Path("")));
}

// The same bursts with a limiter window wide enough for 512-transition
// inserts (2 * 1024 >= 512 + 32): lossless and live.
TEST_F(ClusterTest, LosslessUnderBurstWithWideLimiterWindow) {
  DomainLease domain;
  const std::string out = Path("run");
  const BurstRun run = RunBurstCluster(out, domain.id(), 3,
                                       {"replay.samples_per_insert_tolerance=1024"}, seconds(60));
  EXPECT_TRUE(run.learner_finished) << run.diagnostics << LogTails(Path(""));
  ASSERT_TRUE(FileExists(out + "/report.json")) << LogTails(Path(""));
  const google::protobuf::Struct report = ReadJson(out + "/report.json");
  EXPECT_EQ(Number(report, "actors"), 3);
  EXPECT_EQ(Number(report, "episodes"), 400);
  ExpectLosslessReport(report, LogTails(Path("")));
  // Messages really were bursts: a 64-env actor publishing at >= 512.
  const model::ProcessSummary a0 = ReadSummary(ActorSummaryPath(out, 0));
  EXPECT_GE(a0.transitions_sent(), 512u);
  EXPECT_EQ(a0.transitions_sent() % 512, 0u)
      << "every message holds 512 transitions (64 envs x 8 steps)";
}

// ---------------------------------------------------------------------------
// 5. The replay rejects and counts bad batches from any participant.

// A transition batch for turn_round (state_dim 2) with `count` transitions.
msg::TransitionBatch ValidBatch(const std::string& actor_id, uint64_t sequence, uint32_t count) {
  msg::TransitionBatch b;
  b.actor_id(actor_id);
  b.actor_index(0);
  b.incarnation(1);
  b.sequence_number(sequence);
  b.first_transition(sequence * count);  // every batch of these streams holds `count`
  b.task(1);
  b.state_dim(2);
  b.count(count);
  b.weight_version(0);
  for (uint32_t i = 0; i < count; ++i) {
    b.states().push_back(0.1f * static_cast<float>(i % 10));  // within the observation bounds
    b.states().push_back(-0.2f);
    b.next_states().push_back(0.1f * static_cast<float>(i % 10) + 0.05f);
    b.next_states().push_back(-0.1f);
    b.actions().push_back(0.5f);
    b.rewards().push_back(-0.01f);
    b.terminals().push_back(i + 1 == count ? 1 : 0);
  }
  return b;
}

// The test process as an actor of the replay's run (run id "default",
// process actor-0, incarnation 1: what ValidBatch writes) that sends
// hand-made batches: a transitions writer and a status reader (to see the
// replay's counters).
struct RogueActor {
  explicit RogueActor(int domain)
      : participant(
            domain, "cluster-test-rogue",
            dds::MemberOptions(Paths::QosFile(), "default", "actor", "actor-0", 1, false, "")),
        transitions(participant, dds::kTransitions),
        status(participant, dds::kStatus) {}

  // Waits until the replay's status shows `rejected` rejected batches and
  // `received` stored transitions; returns the last status seen.
  std::optional<msg::ProcessStatus> WaitForReplayStatus(uint64_t rejected, uint64_t received,
                                                        std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    std::optional<msg::ProcessStatus> last;
    msg::ProcessStatus st;
    while (Clock::now() < deadline) {
      status.Wait(milliseconds(200));
      while (status.TakeNext(st)) {
        if (st.role() == "replay") last = st;
      }
      if (last && last->batches_rejected() == rejected &&
          last->transitions_received() == received) {
        break;
      }
    }
    return last;
  }

  dds::Participant participant;
  dds::TransitionWriter transitions;
  dds::StatusReader status;
};

TEST_F(ClusterTest, BadTransitionsRejectedAndCounted) {
  DomainLease domain;
  const std::string out = Path("replay-out");
  RogueActor rogue(domain.id());
  Child replay(TurnRoundReplay(domain, out));
  ASSERT_TRUE(rogue.transitions.WaitForMatch(1, seconds(15))) << replay.Output();

  // One stream (actor-0, incarnation 1, as its participant announces),
  // valid batches of 8 interleaved with bad ones of 4; each batch starts
  // where the previous one ended (a rejected batch still advances it).
  std::vector<msg::TransitionBatch> bad;
  {  // (a) wrong state_dim: guidance-shaped states on a turn_round replay.
    msg::TransitionBatch b = ValidBatch("actor-0", 0, 4);
    b.state_dim(3);
    b.states().assign(12, 0.f);
    b.next_states().assign(12, 0.f);
    bad.push_back(b);
  }
  {  // (b) a NaN reward.
    msg::TransitionBatch b = ValidBatch("actor-0", 0, 4);
    b.rewards()[1] = std::numeric_limits<float>::quiet_NaN();
    bad.push_back(b);
  }
  {  // (c) an Inf state.
    msg::TransitionBatch b = ValidBatch("actor-0", 0, 4);
    b.states()[2] = std::numeric_limits<float>::infinity();
    bad.push_back(b);
  }
  {  // (d) unknown task 7.
    msg::TransitionBatch b = ValidBatch("actor-0", 0, 4);
    b.task(7);
    bad.push_back(b);
  }
  {  // (e) mismatched array lengths (3 actions for 4 transitions).
    msg::TransitionBatch b = ValidBatch("actor-0", 0, 4);
    b.actions().pop_back();
    bad.push_back(b);
  }
  // Interleave valid batches (3 x 8 from one actor, in sequence) with the bad ones.
  std::vector<msg::TransitionBatch> all;
  for (size_t i = 0; i < bad.size(); ++i) {
    if (i < 3) all.push_back(ValidBatch("actor-0", 0, 8));
    all.push_back(bad[i]);
  }
  uint64_t first = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    all[i].sequence_number(i);
    all[i].first_transition(first);
    first += all[i].rewards().size();
  }
  for (const msg::TransitionBatch& b : all) {
    ASSERT_TRUE(rogue.transitions.Write(b)) << "write refused for batch " << b.sequence_number();
  }
  ASSERT_TRUE(rogue.transitions.WaitForAcknowledgments(seconds(10)));
  const auto st = rogue.WaitForReplayStatus(5, 24, seconds(10));
  ASSERT_TRUE(st.has_value()) << "no status from the replay\n" << replay.Output();
  EXPECT_EQ(st->batches_rejected(), 5u);
  EXPECT_EQ(st->transitions_received(), 24u);
  EXPECT_FALSE(st->note().empty()) << "status note names the last rejection";

  replay.Signal(SIGTERM);
  const auto code = replay.Wait(seconds(20));
  ASSERT_TRUE(code.has_value()) << "replay ignored SIGTERM\n" << replay.Output();
  EXPECT_EQ(*code, 130) << replay.Output();  // signal, not a learner stop
  ASSERT_TRUE(FileExists(out + "/replay.json")) << replay.Output();
  const model::ProcessSummary s = ReadSummary(out + "/replay.json");
  EXPECT_EQ(s.batches_rejected(), 5u);
  EXPECT_EQ(s.transitions_received(), 24u);
  EXPECT_EQ(s.transitions_dropped(), 5u * 4u) << "every bad batch's 4 transitions count as dropped";
  std::string reasons;
  for (const auto& [reason, count] : s.dropped_by_reason()) {
    reasons += "[" + reason + "]=" + std::to_string(count) + " ";
  }
  for (const char* needle : {"state_dim 3", "is nan", "is inf", "task 7", "array lengths"}) {
    bool found = false;
    for (const auto& [reason, count] : s.dropped_by_reason()) {
      if (reason.find(needle) != std::string::npos) {
        found = true;
        EXPECT_EQ(count, 4u) << reason;
      }
    }
    EXPECT_TRUE(found) << "no dropped_by_reason entry naming '" << needle << "': " << reasons;
  }
  EXPECT_EQ(s.dropped_by_reason_size(), 5) << reasons;
}

// A batch the replay rejects has been counted as dropped once; the next
// batch of the same actor must not count it again as a sequence gap.
TEST_F(ClusterTest, RejectedBatchIsNotCountedAgainAsSequenceGap) {
  DomainLease domain;
  const std::string out = Path("replay-out");
  RogueActor rogue(domain.id());
  Child replay(TurnRoundReplay(domain, out));
  ASSERT_TRUE(rogue.transitions.WaitForMatch(1, seconds(15))) << replay.Output();
  msg::TransitionBatch corrupt = ValidBatch("actor-0", 1, 8);
  corrupt.rewards()[3] = std::numeric_limits<float>::quiet_NaN();
  for (const msg::TransitionBatch& b :
       {ValidBatch("actor-0", 0, 8), corrupt, ValidBatch("actor-0", 2, 8)}) {
    ASSERT_TRUE(rogue.transitions.Write(b));
  }
  ASSERT_TRUE(rogue.transitions.WaitForAcknowledgments(seconds(10)));
  rogue.WaitForReplayStatus(1, 16, seconds(10));
  replay.Signal(SIGTERM);
  ASSERT_TRUE(replay.Wait(seconds(20)).has_value()) << replay.Output();
  const model::ProcessSummary s = ReadSummary(out + "/replay.json");
  EXPECT_EQ(s.batches_rejected(), 1u);
  EXPECT_EQ(s.transitions_received(), 16u);
  // 24 sent = 16 stored + 8 rejected.
  EXPECT_EQ(s.transitions_dropped(), 8u) << "the rejected batch is counted twice";
  for (const auto& [reason, count] : s.dropped_by_reason()) {
    EXPECT_EQ(reason.find("sequence gap"), std::string::npos) << reason << " = " << count;
  }
}

// "on Control stop (or a signal) stops serving, drains what actors already
// sent (stored without the limiter: accepted data is never lost)"
// (replay/service.h). Here no learner samples, so the rate limiter holds the
// stream back for a while before the stop; everything the actor's writes had
// delivered must still be stored.
TEST_F(ClusterTest, ReplayDrainsEverythingAcceptedAfterLongBackPressure) {
  DomainLease domain;
  const std::string out = Path("replay-out");
  RogueActor rogue(domain.id());
  Child replay(TurnRoundReplay(domain, out));
  ASSERT_TRUE(rogue.transitions.WaitForMatch(1, seconds(15))) << replay.Output();
  // The limiter admits 96 transitions without sampling (min_size 32 +
  // tolerance 64); 12 batches of 32 = 384 fit in the DDS queues (64 at the
  // writer, 16 at the replay's reader) behind the one it holds.
  constexpr int kBatches = 12;
  for (int i = 0; i < kBatches; ++i) {
    // A refused write is back-pressure (the actor retries too); give up after 5 s.
    const auto deadline = Clock::now() + seconds(5);
    while (!rogue.transitions.Write(ValidBatch("actor-0", static_cast<uint64_t>(i), 32))) {
      ASSERT_LT(Clock::now(), deadline) << "batch " << i << " never accepted";
    }
  }
  ASSERT_TRUE(rogue.transitions.WaitForAcknowledgments(seconds(10)))
      << "replay did not take delivery";
  const auto st = rogue.WaitForReplayStatus(0, 96, seconds(10));
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->transitions_received(), 96u) << "the limiter should hold the rest back";
  std::this_thread::sleep_for(
      seconds(3));  // back-pressure lasts longer than the drain's 1 s idle time
  replay.Signal(SIGTERM);
  ASSERT_TRUE(replay.Wait(seconds(30)).has_value()) << replay.Output();
  const model::ProcessSummary s = ReadSummary(out + "/replay.json");
  EXPECT_EQ(s.transitions_received() + s.transitions_dropped(), 32u * kBatches)
      << "delivered transitions vanished at stop: received " << s.transitions_received()
      << ", dropped " << s.transitions_dropped();
  EXPECT_EQ(s.transitions_received(), 32u * kBatches);
}

// ---------------------------------------------------------------------------
// 6. An actor facing a fake learner + replay (the test process).

// Plays replay and learner for one actor: takes its transitions and episodes
// (so it can run), publishes weights and control, watches its status.
class FakeLearner {
 public:
  explicit FakeLearner(int domain)
      : replay_(domain, "cluster-test-fake-replay",
                dds::MemberOptions(Paths::QosFile(), "default", "replay", "replay",
                                   kReplayIncarnation, false, "")),
        participant_(domain, "cluster-test-fake-learner",
                     dds::MemberOptions(Paths::QosFile(), "default", "learner", "learner",
                                        kLearnerIncarnation, false, "")),
        transitions_(replay_, dds::kTransitions),
        replay_status_(replay_, dds::kStatus),
        acks_(replay_, dds::kAcks),
        episodes_(participant_, dds::kEpisodes),
        status_(participant_, dds::kStatus),
        peer_status_(participant_, dds::kStatus),
        weights_(participant_, dds::kWeights),
        control_(participant_, dds::kControl),
        thread_([this] { Loop(); }) {}

  ~FakeLearner() {
    stop_ = true;
    transitions_.Wake();
    thread_.join();
  }

  struct Received {
    uint64_t sequence;
    uint64_t weight_version;
    double action_sum;
    uint32_t count;
  };

  void PublishWeights(const msg::ActorWeights& w) {
    if (!weights_.Write(w)) ADD_FAILURE() << "weights write refused";
  }
  void PublishStop() {
    msg::Control c;
    c.command(msg::CONTROL_STOP);
    c.reason("test stop");
    if (!control_.Write(c)) ADD_FAILURE() << "control write refused";
  }

  // Waits until the actor's status satisfies `pred`.
  template <typename Pred>
  bool WaitForStatus(Pred pred, std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (last_status_ && pred(*last_status_)) return true;
      }
      std::this_thread::sleep_for(milliseconds(20));
    }
    return false;
  }
  msg::ProcessStatus LastStatus() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_status_.value_or(msg::ProcessStatus{});
  }
  std::vector<Received> Batches() {
    std::lock_guard<std::mutex> lock(mutex_);
    return batches_;
  }
  size_t BatchCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return batches_.size();
  }
  bool WaitForBatches(size_t n, std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (BatchCount() < n) {
      if (Clock::now() > deadline) return false;
      std::this_thread::sleep_for(milliseconds(10));
    }
    return true;
  }

 private:
  void Loop() {
    msg::TransitionBatch b;
    msg::EpisodeResult e;
    msg::ProcessStatus st;
    auto next_peer_status = Clock::now();
    while (!stop_) {
      // The actor starts only once it has heard the replay and the learner.
      if (Clock::now() >= next_peer_status) {
        msg::ProcessStatus peer;
        peer.process("replay");
        peer.role("replay");
        peer.incarnation(kReplayIncarnation);
        (void)replay_status_.Write(peer);
        peer.process("learner");
        peer.role("learner");
        peer.incarnation(kLearnerIncarnation);
        (void)peer_status_.Write(peer);
        next_peer_status = Clock::now() + milliseconds(200);
      }
      transitions_.Wait(milliseconds(20));
      bool got = false;
      while (transitions_.TakeNext(b)) {
        const double sum = std::accumulate(b.actions().begin(), b.actions().end(), 0.0);
        std::lock_guard<std::mutex> lock(mutex_);
        batches_.push_back({b.sequence_number(), b.weight_version(), sum, b.count()});
        // Acknowledged as stored, as the replay does (the actor's window).
        acked_[b.incarnation()] =
            std::max(acked_[b.incarnation()], b.first_transition() + b.count());
        got = true;
      }
      if (got) {
        msg::StreamAck ack;
        ack.stream(1);
        ack.consumer_incarnation(kReplayIncarnation);
        std::lock_guard<std::mutex> lock(mutex_);
        for (const auto& [incarnation, next] : acked_) {
          ack.producer_incarnations().push_back(incarnation);
          ack.next().push_back(next);
        }
        (void)acks_.Write(ack);
      }
      while (episodes_.TakeNext(e)) {
      }
      while (status_.TakeNext(st)) {
        if (st.role() != "actor") continue;
        std::lock_guard<std::mutex> lock(mutex_);
        last_status_ = st;
      }
    }
  }

  static constexpr uint64_t kReplayIncarnation = 0x7e57, kLearnerIncarnation = 0x1ea7;
  dds::Participant replay_;       // poses as the replay
  dds::Participant participant_;  // poses as the learner
  dds::TransitionReader transitions_;
  dds::StatusWriter replay_status_;
  dds::AckWriter acks_;
  dds::EpisodeReader episodes_;
  dds::StatusReader status_;
  dds::StatusWriter peer_status_;
  dds::WeightsWriter weights_;
  dds::ControlWriter control_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<Received> batches_;                  // GUARDED_BY(mutex_)
  std::map<uint64_t, uint64_t> acked_;             // GUARDED_BY(mutex_)
  std::optional<msg::ProcessStatus> last_status_;  // GUARDED_BY(mutex_)
  std::thread thread_;                             // last: starts after the rest
};

// The learner's initial turn_round actor (what airdrop-actor starts with)
// with its output bias set to `output_bias`: tanh saturates, so the actor's
// actions are about sign(output_bias) whatever the noise.
msg::ActorWeights TurnRoundWeights(uint64_t version, float output_bias, uint8_t task = 1) {
  auto cfg = config::BuildConfig("", config::TURN_ROUND, {});
  EXPECT_TRUE(cfg.ok());
  Ddpg ddpg(DdpgOptions::FromConfig(*cfg));
  const Mlp& actor = ddpg.actor();
  std::vector<float> params = actor.FlatParams();
  params.back() = output_bias;  // layers in order, W then b: the last is the output bias
  msg::ActorWeights w;
  w.version(version);
  w.task(task);
  w.layer_sizes(actor.LayerSizes());
  w.activations(actor.Activations());
  w.params(params);
  return w;
}

// Mean action over batches [from, to) of `batches` with weight_version `version`.
double MeanAction(const std::vector<FakeLearner::Received>& batches, size_t from, size_t to,
                  uint64_t version, uint64_t* transitions) {
  double sum = 0;
  uint64_t n = 0;
  for (size_t i = from; i < std::min(to, batches.size()); ++i) {
    if (batches[i].weight_version != version) continue;
    sum += batches[i].action_sum;
    n += batches[i].count;
  }
  *transitions = n;
  return n ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
}

TEST_F(ClusterTest, MismatchedWeightsRejectedActorKeepsWeights) {
  DomainLease domain;
  const std::string out = Path("actor-out");
  std::filesystem::create_directories(out);
  FakeLearner fake(domain.id());
  Child actor(Process(Paths::Actor(),
                      {"--domain", domain.str(), "--qos", Paths::QosFile(), "--out", out, "--task",
                       "turn_round", "--index", "0", "--peer-timeout", "20"},
                      "actor-0"));
  ASSERT_TRUE(fake.WaitForStatus([](const msg::ProcessStatus&) { return true; }, seconds(20)))
      << "no status from the actor\n"
      << actor.Output();

  // Wrong layer sizes (2x16x1 for a 2x32x64x1 net), with a parameter count
  // that fits the claimed shape: only the shape is wrong.
  msg::ActorWeights wrong;
  wrong.version(5);
  wrong.task(1);
  wrong.layer_sizes({2, 16, 1});
  wrong.activations({2, 2});
  wrong.params(std::vector<float>(2 * 16 + 16 + 16 + 1, 0.25f));
  fake.PublishWeights(wrong);
  ASSERT_TRUE(fake.WaitForStatus(
      [](const msg::ProcessStatus& s) {
        return s.note().find("rejected weights v5") != std::string::npos;
      },
      seconds(10)))
      << "actor status note: " << fake.LastStatus().note() << "\n"
      << actor.Output();
  EXPECT_EQ(fake.LastStatus().weight_version(), 0u) << "kept its initial weights";

  // Good weights afterwards are applied.
  fake.PublishWeights(TurnRoundWeights(6, -20.f));
  ASSERT_TRUE(fake.WaitForStatus(
      [](const msg::ProcessStatus& s) { return s.weight_version() == 6; }, seconds(10)))
      << "weight_version " << fake.LastStatus().weight_version() << "\n"
      << actor.Output();
  // And they act: output bias -20 saturates the policy at -1.
  const size_t mark = fake.BatchCount();
  ASSERT_TRUE(fake.WaitForBatches(mark + 60, seconds(20)));
  uint64_t n = 0;
  const double mean = MeanAction(fake.Batches(), mark, mark + 60, 6, &n);
  ASSERT_GT(n, 500u);
  EXPECT_LT(mean, -0.5) << "v6 weights (output bias -20) do not drive the actor";

  fake.PublishStop();
  const auto code = actor.Wait(seconds(30));
  ASSERT_TRUE(code.has_value()) << "actor ignored Control stop\n" << actor.Output();
  EXPECT_EQ(*code, 0) << actor.Output();
  const model::ProcessSummary s = ReadSummary(ActorSummaryPath(out, 0));
  EXPECT_EQ(s.weights_rejected(), 1u);
  EXPECT_EQ(s.weight_updates_applied(), 1u);
  EXPECT_EQ(s.weight_version_first(), 6u);
  EXPECT_EQ(s.weight_version_last(), 6u);
  // Lossless to its one reader, sequence numbers without gaps.
  const auto batches = fake.Batches();
  uint64_t received = 0;
  for (size_t i = 0; i < batches.size(); ++i) {
    received += batches[i].count;
    ASSERT_EQ(batches[i].sequence, i) << "sequence gap at batch " << i;
  }
  EXPECT_EQ(s.transitions_sent(), received);
}

// Weights for the other task, with shapes that happen to fit, must be
// rejected without touching the policy ("a mismatched message is rejected,
// weights kept", actor_app.h).
TEST_F(ClusterTest, WrongTaskWeightsRejectedWithoutChangingPolicy) {
  DomainLease domain;
  const std::string out = Path("actor-out");
  std::filesystem::create_directories(out);
  FakeLearner fake(domain.id());
  Child actor(Process(Paths::Actor(),
                      {"--domain", domain.str(), "--qos", Paths::QosFile(), "--out", out, "--task",
                       "turn_round", "--index", "0", "--peer-timeout", "20"},
                      "actor-0"));
  ASSERT_TRUE(fake.WaitForStatus([](const msg::ProcessStatus&) { return true; }, seconds(20)))
      << actor.Output();
  fake.PublishWeights(TurnRoundWeights(6, -20.f));
  ASSERT_TRUE(fake.WaitForStatus(
      [](const msg::ProcessStatus& s) { return s.weight_version() == 6; }, seconds(10)))
      << actor.Output();
  // Same shapes, task 2 (guidance), output bias +20.
  fake.PublishWeights(TurnRoundWeights(7, +20.f, /*task=*/2));
  ASSERT_TRUE(fake.WaitForStatus(
      [](const msg::ProcessStatus& s) {
        return s.note().find("rejected weights v7") != std::string::npos;
      },
      seconds(10)))
      << "note: " << fake.LastStatus().note();
  EXPECT_EQ(fake.LastStatus().weight_version(), 6u);
  // Skip what was in flight (8 at the writer + 16 at the reader), then measure.
  const size_t mark = fake.BatchCount() + 32;
  ASSERT_TRUE(fake.WaitForBatches(mark + 60, seconds(20)));
  uint64_t n = 0;
  const double mean = MeanAction(fake.Batches(), mark, mark + 60, 6, &n);
  ASSERT_GT(n, 500u);
  EXPECT_LT(mean, -0.5)
      << "batches still labelled weight v6 act with the rejected v7 parameters (mean action "
      << mean << "): the rejected weights were loaded into the policy";
  fake.PublishStop();
  ASSERT_TRUE(actor.Wait(seconds(30)).has_value()) << actor.Output();
  const model::ProcessSummary s = ReadSummary(ActorSummaryPath(out, 0));
  EXPECT_EQ(s.weights_rejected(), 1u);
  EXPECT_EQ(s.weight_updates_applied(), 1u);
  EXPECT_EQ(s.weight_version_last(), 6u);
}

// ---------------------------------------------------------------------------
// 7. airdrop-spy sees every topic of a live cluster.

TEST_F(ClusterTest, SpySeesEveryTopic) {
  DomainLease domain;
  const std::string out = Path("run");
  SpawnOptions spy_options = Process(
      Paths::Spy(),
      {"--domain", domain.str(), "--json", "--duration", "90", "--qos", Paths::QosFile()}, "spy");
  spy_options.stdout_path = Path("spy.jsonl");
  spy_options.stderr_path = Path("spy.err");
  Child spy(spy_options);
  {
    // The spy subscribes to every topic in its constructor, status last:
    // once a status writer matches it, all its readers exist.
    dds::Participant probe(domain.id(), "cluster-test-probe", Paths::QosFile());
    dds::StatusWriter status(probe, dds::kStatus);
    ASSERT_TRUE(status.WaitForMatch(1, seconds(15))) << ReadFile(Path("spy.err"));
  }
  const RunResult r = RunToCompletion(
      RunLocal({"--task", "turn_round", "--actors", "1", "--episodes", "200", "--domain",
                domain.str(), "--out", out, "--set", "eval.episodes=100"},
               "run_local"),
      seconds(45));  // about 4 s when healthy
  // A spy that is already running can stall the cluster: see
  // ActorWaitsForReplayAndLearnerNotForAMonitor.
  ASSERT_TRUE(r.exit_code.has_value()) << "run_local.sh stalled with the spy watching\n"
                                       << LogTails(out);
  ASSERT_EQ(*r.exit_code, 0) << r.output << r.errors << LogTails(out);
  {
    const google::protobuf::Struct report = ReadJson(out + "/report.json");
    ExpectLosslessReport(report, LogTails(out));
  }
  std::this_thread::sleep_for(milliseconds(500));
  spy.Signal(SIGINT);
  const auto code = spy.Wait(seconds(10));
  ASSERT_TRUE(code.has_value()) << "spy ignored SIGINT";
  EXPECT_EQ(*code, 0) << ReadFile(Path("spy.err"));

  const std::string lines = ReadFile(Path("spy.jsonl"));
  std::map<std::string, size_t> per_topic;
  std::istringstream text(lines);
  for (std::string line; std::getline(text, line);) {
    ASSERT_TRUE(line.rfind("{\"topic\":\"", 0) == 0 && line.back() == '}')
        << "not a JSON line: " << line;
    const size_t begin = 10;
    per_topic[line.substr(begin, line.find('"', begin) - begin)]++;
  }
  std::string seen;
  for (const auto& [topic, count] : per_topic) seen += topic + "=" + std::to_string(count) + " ";
  for (const dds::TopicSpec& topic : dds::kAllTopics) {
    EXPECT_GT(per_topic[std::string(topic.short_name)], 0u)
        << "no " << topic.short_name << " line; seen " << seen;
  }
  EXPECT_NE(lines.find("{\"topic\":\"control\",\"command\":\"CONTROL_STOP\""), std::string::npos)
      << "no stop on control";
  EXPECT_EQ(per_topic.size(), dds::kAllTopics.size()) << seen;
}

// "It starts once a replay service and a learner are matched (so nothing is
// published into the void)" (actor/actor_app.h). A monitoring tool such as
// airdrop-spy reads transitions and episodes with BEST_EFFORT readers; it is
// neither, and an actor that sees only it must not start.
TEST_F(ClusterTest, ActorWaitsForReplayAndLearnerNotForAMonitor) {
  DomainLease domain;
  const std::string out = Path("actor-out");
  std::filesystem::create_directories(out);
  dds::Participant monitor(domain.id(), "cluster-test-monitor", Paths::QosFile());
  dds::TransitionReader transitions(monitor, dds::kTransitions.name, dds::kMonitorProfile);
  dds::EpisodeReader episodes(monitor, dds::kEpisodes.name, dds::kMonitorProfile);
  Child actor(Process(Paths::Actor(),
                      {"--domain", domain.str(), "--qos", Paths::QosFile(), "--out", out, "--task",
                       "turn_round", "--index", "0", "--peer-timeout", "3"},
                      "actor-0"));
  const auto code = actor.Wait(seconds(8));
  msg::TransitionBatch b;
  size_t seen = 0;
  while (transitions.TakeNext(b)) ++seen;
  EXPECT_EQ(seen, 0u) << "the actor published transitions (" << seen
                      << " batches taken by the monitor) with no replay service on the domain";
  ASSERT_TRUE(code.has_value())
      << "actor still running 8 s after start (--peer-timeout 3) with no learner/replay\n"
      << actor.Output();
  EXPECT_EQ(*code, 4) << "expected the missing-peer exit (4) after --peer-timeout\n"
                      << actor.Output();
  EXPECT_NE(actor.Output().find("giving up: no heartbeat from"), std::string::npos)
      << actor.Output();
}

// ---------------------------------------------------------------------------
// 8. SIGTERM to run_local.sh stops the whole cluster cleanly.

// Whether a /dev/shm entry belongs to the shared-memory ports of `domain`
// (fastrtps_port<N>, its _el lock and sem.fastrtps_port<N>_mutex, with N in
// the domain's port range 7400 + 250 * domain + [0, 250)).
bool IsPortOfDomain(const std::string& name, int domain) {
  const size_t at = name.find("fastrtps_port");
  if (at == std::string::npos) return false;
  const int port = std::atoi(name.c_str() + at + 13);
  return port >= 7400 + 250 * domain && port < 7400 + 250 * (domain + 1);
}

TEST_F(ClusterTest, CleanShutdownOnSigterm) {
  DomainLease domain;
  const std::string out = Path("run");
  const std::set<std::string> shm_before = ShmEntries();
  Child run_local(
      RunLocal({"--task", "guidance", "--actors", "2", "--domain", domain.str(), "--out", out},
               "run_local"));
  const auto started = Clock::now();
  const bool progressed = WaitForFileContaining(Path("run_local.out"), "[train]", seconds(20));
  if (!progressed) std::this_thread::sleep_for(seconds(3) - (Clock::now() - started));
  ASSERT_TRUE(run_local.Running()) << "run_local.sh ended before SIGTERM\n"
                                   << run_local.Output() << LogTails(out);
  ASSERT_FALSE(ProcessesMentioning(out).empty());

  run_local.Signal(SIGTERM);  // the script only, as `kill <pid>` would
  const auto sent = Clock::now();
  const auto code = run_local.Wait(seconds(15));
  const double took = std::chrono::duration<double>(Clock::now() - sent).count();
  ASSERT_TRUE(code.has_value()) << "run_local.sh still running 15 s after SIGTERM\n"
                                << LogTails(out);
  EXPECT_NE(*code, 0) << "an interrupted run must not look successful";
  EXPECT_NE(run_local.Errors().find("interrupted"), std::string::npos) << run_local.Errors();
  std::printf("[cluster] run_local.sh exited %d, %.1f s after SIGTERM\n", *code, took);

  // Nothing of the run is left: check at once (run_local.sh waited for its
  // children), and again a few seconds later for the report.
  const std::vector<std::string> left = ProcessesMentioning(out);
  std::string left_text;
  for (const std::string& p : left) left_text += "  " + p + "\n";
  EXPECT_TRUE(left.empty()) << "processes of the run still alive after run_local.sh exited:\n"
                            << left_text;

  // Every process got the stop and wrote its exit summary: the replay and the
  // actors, and the learner (whose checkpoint an interrupted run should keep).
  EXPECT_TRUE(FileExists(out + "/replay.json")) << LogTails(out);
  EXPECT_FALSE(ActorSummaryPath(out, 0).empty()) << LogTails(out);
  EXPECT_FALSE(ActorSummaryPath(out, 1).empty()) << LogTails(out);
  EXPECT_TRUE(FileExists(out + "/learner.json"))
      << "the learner never wrote its summary: it did not get SIGTERM (run_local.sh signals the "
         "pid of "
         "`tee`, the last command of the learner's pipeline, not the learner)\n"
      << LogTails(out);
  EXPECT_TRUE(FileExists(out + "/checkpoint.pb"));

  // Shared memory: nothing new of this run's domain, and no new Fast DDS
  // segment that no live process maps (a leak `fastdds shm clean` must fix).
  std::this_thread::sleep_for(milliseconds(200));
  std::string leaked;
  for (const std::string& name : ShmEntries()) {
    if (shm_before.count(name) != 0 || name.find("fastrtps") == std::string::npos) continue;
    if (IsPortOfDomain(name, domain.id()) || !ShmMappedByAnyProcess(name)) {
      leaked += "  /dev/shm/" + name + "\n";
    }
  }
  EXPECT_TRUE(leaked.empty()) << "shared memory left behind by the run:\n" << leaked;

  std::this_thread::sleep_for(seconds(3));
  const std::vector<std::string> late = ProcessesMentioning(out);
  EXPECT_TRUE(late.empty()) << late.size() << " process(es) of the run still alive 3 s later";
}

// ---------------------------------------------------------------------------
// 9. Two clusters side by side on different domains.

TEST_F(ClusterTest, TwoDomainsSideBySide) {
  DomainLease domain_a(1), domain_b(2);
  ASSERT_NE(domain_a.id(), domain_b.id());
  const std::string out_a = Path("run-a"), out_b = Path("run-b");
  const int budget_a = 300, budget_b = 500;
  Child a(RunLocal(
      {"--task", "turn_round", "--actors", "1", "--episodes", std::to_string(budget_a), "--domain",
       domain_a.str(), "--out", out_a, "--seed", "3", "--set", "eval.episodes=100"},
      "run_local_a"));
  Child b(RunLocal(
      {"--task", "turn_round", "--actors", "1", "--episodes", std::to_string(budget_b), "--domain",
       domain_b.str(), "--out", out_b, "--seed", "4", "--set", "eval.episodes=100"},
      "run_local_b"));
  const auto code_a = a.Wait(seconds(120));
  const auto code_b = b.Wait(seconds(120));
  ASSERT_TRUE(code_a.has_value() && code_b.has_value()) << LogTails(out_a) << LogTails(out_b);
  ASSERT_EQ(*code_a, 0) << a.Output() << a.Errors() << LogTails(out_a);
  ASSERT_EQ(*code_b, 0) << b.Output() << b.Errors() << LogTails(out_b);
  for (const auto& [out, budget, seed] :
       {std::tuple{out_a, budget_a, 3}, std::tuple{out_b, budget_b, 4}}) {
    SCOPED_TRACE(out);
    const google::protobuf::Struct report = ReadJson(out + "/report.json");
    EXPECT_EQ(Number(report, "episodes"), budget);
    EXPECT_EQ(Number(report, "seed"), seed);
    EXPECT_EQ(Number(report, "actors"), 1);
    ExpectLosslessReport(report, LogTails(out));
    const model::ProcessSummary replay = ReadSummary(out + "/replay.json");
    const model::ProcessSummary actor = ReadSummary(ActorSummaryPath(out, 0));
    EXPECT_EQ(replay.transitions_received(), actor.transitions_sent()) << "crosstalk or loss";
    EXPECT_EQ(replay.batches_rejected(), 0u);
    const model::ProcessSummary learner = ReadSummary(out + "/learner.json");
    EXPECT_EQ(learner.episodes(), static_cast<uint64_t>(budget));
    // The learner counted only its own actor's episodes (plus none from the other run).
    EXPECT_LE(learner.episodes(), actor.episodes());
  }
}

// ---------------------------------------------------------------------------
// 10. Bad flags fail early, naming the flag.

TEST_F(ClusterTest, BadFlags) {
  struct Case {
    std::vector<std::string> args;
    std::string flag;
  };
  const std::string out = Path("never");
  for (const Case& c : {Case{{"--actors", "0"}, "--actors"}, Case{{"--task", "foo"}, "--task"},
                        Case{{"--domain", "999"}, "--domain"},
                        Case{{"--actors", "2", "--frobnicate"}, "--frobnicate"}}) {
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"--out", out});
    const RunResult r = RunToCompletion(RunLocal(args, "run_local"), seconds(30));
    SCOPED_TRACE(c.flag);
    ASSERT_TRUE(r.exit_code.has_value());
    EXPECT_NE(*r.exit_code, 0);
    EXPECT_NE(r.errors.find(c.flag), std::string::npos) << r.errors;
    EXPECT_FALSE(FileExists(out)) << "nothing is started or written on a bad flag";
  }
  {
    const RunResult r = RunToCompletion(Process(Paths::Actor(), {"--bogus"}, "actor"), seconds(10));
    ASSERT_TRUE(r.exit_code.has_value());
    EXPECT_EQ(*r.exit_code, 2);
    EXPECT_NE(r.output.find("unknown flag"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("--bogus"), std::string::npos) << r.output;
  }
  {
    DomainLease domain;
    const RunResult r = RunToCompletion(
        Process(Paths::Replay(), {"--domain", domain.str(), "--set", "replay.alpha=-1"}, "replay"),
        seconds(10));
    ASSERT_TRUE(r.exit_code.has_value()) << "replay started despite a bad config";
    EXPECT_NE(*r.exit_code, 0);
    EXPECT_NE(r.output.find("replay.alpha"), std::string::npos) << r.output;
  }
  {
    DomainLease domain;
    const RunResult r = RunToCompletion(
        RunLocal({"--domain", domain.str(), "--out", out, "--set", "replay.alpha=-1"},
                 "run_local_alpha"),
        seconds(30));
    ASSERT_TRUE(r.exit_code.has_value());
    EXPECT_NE(*r.exit_code, 0);
    EXPECT_NE(r.errors.find("replay.alpha"), std::string::npos) << r.errors;
  }
  for (const std::string& garbage :
       {std::string("\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff", 11),
        std::string("this is not a policy\n")}) {
    const std::string policy = Path("corrupt-policy.pb");
    std::ofstream(policy, std::ios::binary) << garbage;
    const RunResult r =
        RunToCompletion(Process(Paths::Eval(), {"--policy", policy}, "eval"), seconds(30));
    ASSERT_TRUE(r.exit_code.has_value());
    EXPECT_NE(*r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("corrupt-policy.pb"), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace airdrop::cluster_test
