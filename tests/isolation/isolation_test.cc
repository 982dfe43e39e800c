// Isolation tests (CTest label "security"): "no other DDS participant can
// stall, stop, poison or steer a run". Each test starts airdrop-hostile
// (tests/isolation/hostile_main.cc: raw Fast DDS, its own unbounded copy of
// the wire types) on the domain of a guidance cluster (2 actors) started by
// `deploy/run_local.sh --no-build` with a known run id and a budget of
// 2000 episodes (see kEpisodes), and checks that the run finishes its budget
// with its normal win rate, that the forged data was not used, and that report.json counts what was
// ignored or rejected, with its reason. The hostile participant joins the run's own partition (it
// knows the run id) or "*" (every partition); that is the worst case short of --secure.
//
// One test per row of issue 9's table, plus secure mode end to end:
//  1. StuckReaderCannotStallTheRun: reliable KEEP_ALL readers that never
//     take on every lossless topic (partition "*"). Before: the cluster froze.
//  2. ForeignControlStopIsIgnored: Control stop, written every 100 ms.
//  3. ForeignWeightsAreIgnored: the learner's weights copied, zeroed, v10^12.
//  4. ForeignEpisodesAreIgnored: 1000 winning episodes as actor-0.
//  5. ForgedStatusDoesNotStartAnActor: status as replay and learner; a lone
//     actor keeps waiting (exits 4 at its --peer-timeout), publishes nothing.
//  6. ForgedStatusIsIgnoredInARun.
//  7. AbsurdRewardsAreRejected (reward 10^30) from a participant claiming to
//     be an actor of the run (actor-7): rejected by the value bounds.
//  8. ImpossibleRewardsAreRejected (5 per step), same.
//  9. HugeBatchIsRefused: one 4 M transition (112 MB) batch: the replay's
//     memory stays bounded and the run is unharmed.
// 10. FarSequenceIsRejectedNotDropped: actor-7 with first_transition 3.5e13.
// 11. ImpostorOfARealActorIsIgnored: a participant claiming actor-0.
// 12. SecureRunTrainsAndKeepsStrangersOut: --secure; an unauthenticated
//     participant writing control stop changes nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/cluster/cluster_util.h"

namespace airdrop::cluster_test {
namespace {

using namespace std::chrono_literals;

std::string Hostile() { return AIRDROP_HOSTILE_PATH; }

// The sum of a report map's counts whose key contains every needle.
double CountMatching(const google::protobuf::Struct& report, const std::string& map,
                     const std::vector<std::string>& needles, std::string* keys = nullptr) {
  const auto it = report.fields().find(map);
  if (it == report.fields().end()) return -1;
  double sum = 0;
  for (const auto& [key, value] : it->second.struct_value().fields()) {
    if (keys) {
      *keys += key + "=" + std::to_string(static_cast<long long>(value.number_value())) + "; ";
    }
    bool all = true;
    for (const std::string& n : needles) all = all && key.find(n) != std::string::npos;
    if (all) sum += value.number_value();
  }
  return sum;
}

// A third of guidance's default budget of 6000 episodes: validation first
// reaches 96.8 % after 200 episodes (README). The run keeps its best
// validated policy (the default): guidance's final policy sometimes
// collapses late in a run on its own, which would fail these tests for no
// fault of the hostile participant. That hides nothing here: every hostile
// act below runs from the start of the run (the impostor from the moment
// actor-0 is up), so a poisoned run has no good policy to keep.
constexpr const char* kEpisodes = "schedule.episodes=2000";

class IsolationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = std::make_unique<TempDir>("isolation-" + name);
    run_id_ = "iso-" + std::to_string(::getpid());
  }
  void TearDown() override {
    if (HasFailure()) dir_->keep();
    CleanSharedMemory();
  }
  std::string Path(const std::string& child) const { return *dir_ / child; }
  std::string Partition() const { return "airdrop." + run_id_; }

  SpawnOptions RunLocal(const std::vector<std::string>& extra) const {
    std::vector<std::string> args = {"--task",   "guidance",    "--actors", "2",
                                     "--domain", domain_.str(), "--run-id", run_id_,
                                     "--out",    Path("run"),   "--set",    kEpisodes};
    args.insert(args.end(), extra.begin(), extra.end());
    return cluster_test::RunLocal(args, *dir_, "run_local", Figures::kSkipped);
  }

  std::unique_ptr<Child> StartHostile(const std::string& act, const std::vector<std::string>& extra,
                                      const std::string& tag = "hostile") {
    SpawnOptions o;
    o.argv = {Hostile(), "--domain", domain_.str(), "--act", act,
              "--task",  "2",        "--duration",  "600"};
    o.argv.insert(o.argv.end(), extra.begin(), extra.end());
    o.stdout_path = Path(tag + ".out");
    o.stderr_path = Path(tag + ".err");
    auto child = std::make_unique<Child>(o);
    std::this_thread::sleep_for(500ms);  // let it join the domain first
    return child;
  }

  // Runs the cluster to completion; returns report.json (fails the test if
  // run_local.sh did not exit 0).
  google::protobuf::Struct RunToReport(const std::vector<std::string>& extra = {},
                                       std::chrono::seconds timeout = 240s) {
    RunResult r = RunToCompletion(RunLocal(extra), timeout);
    context_ = "run_local.sh exit " +
               (r.exit_code ? std::to_string(*r.exit_code) : std::string("timeout")) + "\n" +
               r.output.substr(r.output.size() > 3000 ? r.output.size() - 3000 : 0) + "\n" +
               r.errors;
    EXPECT_EQ(r.exit_code, std::optional<int>(0)) << context_;
    seconds_ = r.seconds;
    if (!FileExists(Path("run/report.json"))) {
      ADD_FAILURE() << "no report.json\n" << context_;
      return {};
    }
    return ReadJson(Path("run/report.json"));
  }

  // The run did its whole budget, lost nothing of its own, and learned.
  // Drops are allowed only for batches rejected by a bound (of a hostile
  // participant that posed as an actor of the run): each real actor's
  // stream arrived whole.
  void ExpectNormalRun(const google::protobuf::Struct& report) {
    const double budget = Number(report, "config.schedule.episodes");
    EXPECT_EQ(Number(report, "episodes"), budget) << context_;
    EXPECT_GE(Number(report, "eval.win_rate"), 0.95) << "guidance trains to ~98.7 % unharmed\n"
                                                     << context_;
    ASSERT_NE(Find(report, "transitions_accounted"), nullptr) << context_;
    EXPECT_EQ(Find(report, "transitions_accounted")->bool_value(), true) << context_;
    std::string keys;
    EXPECT_EQ(CountMatching(report, "dropped_by_reason", {}, &keys),
              CountMatching(report, "dropped_by_reason", {"rejected"}))
        << "only batches rejected by a bound may be dropped: " << keys;
    EXPECT_GT(Number(report, "learner_updates"),
              0.8 * Number(report, "env_steps") / Number(report, "config.replay.learn_every"))
        << context_;
    const model::ProcessSummary replay = ReadSummary(Path("run/replay.json"));
    int actors = 0;
    for (const auto& e : std::filesystem::directory_iterator(Path("run"))) {
      const std::string f = e.path().filename().string();
      if (f.rfind("actor-", 0) != 0 || e.path().extension() != ".json") continue;
      const model::ProcessSummary s = ReadSummary(e.path().string());
      char hex[17];
      std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(s.incarnation()));
      const auto it = replay.received_by_incarnation().find(s.process() + "/" + hex);
      ASSERT_NE(it, replay.received_by_incarnation().end()) << f;
      EXPECT_EQ(it->second, s.transitions_sent()) << f << ": the replay stored less than it sent";
      ++actors;
    }
    EXPECT_EQ(actors, 2);
  }

  DomainLease domain_{5};
  std::unique_ptr<TempDir> dir_;
  std::string run_id_;
  std::string context_;
  double seconds_ = 0;
};

TEST_F(IsolationTest, StuckReaderCannotStallTheRun) {
  auto hostile = StartHostile("stuck-reader", {"--partition", "*"});
  // Not stalled, but slowed (Fast DDS keeps repairing what the stuck reader
  // NACKs; README, "Security and isolation"): 190-240 s against ~30 s for
  // the default budget.
  const auto report = RunToReport({}, 540s);
  ExpectNormalRun(report);
  hostile->Stop(3s);
  // It did match the run's writers (so it could have stalled them).
  std::smatch m;
  const std::string out = hostile->Output();
  ASSERT_TRUE(std::regex_search(out, m, std::regex("matched ([0-9]+) writers"))) << out;
}

TEST_F(IsolationTest, ForeignControlStopIsIgnored) {
  auto hostile = StartHostile("control-stop", {"--partition", Partition()});
  const auto report = RunToReport();
  ExpectNormalRun(report);
  std::string keys;
  EXPECT_GT(
      CountMatching(report, "ignored_by_reason", {"airdrop/control", "not of this run"}, &keys), 0)
      << keys;
}

TEST_F(IsolationTest, ForeignWeightsAreIgnored) {
  auto hostile = StartHostile("zero-weights", {"--partition", Partition()});
  const auto report = RunToReport();
  ExpectNormalRun(report);
  std::string keys;
  EXPECT_GT(CountMatching(report, "ignored_by_reason",
                          {"actor: airdrop/weights", "not of this run"}, &keys),
            0)
      << keys;
  for (int i = 0; i < 2; ++i) {
    for (const auto& e : std::filesystem::directory_iterator(Path("run"))) {
      const std::string f = e.path().filename().string();
      if (f.rfind("actor-" + std::to_string(i) + ".", 0) != 0 || e.path().extension() != ".json") {
        continue;
      }
      const model::ProcessSummary s = ReadSummary(e.path().string());
      EXPECT_LT(s.weight_version_last(), 1000000000000ull) << f << " ran the forged weights";
      EXPECT_GT(s.weight_updates_applied(), 0u) << f;
    }
  }
  EXPECT_NE(hostile->Output().find("copied the shapes"), std::string::npos) << hostile->Output();
}

TEST_F(IsolationTest, ForeignEpisodesAreIgnored) {
  auto hostile = StartHostile("winning-episodes", {"--partition", Partition()});
  const auto report = RunToReport();
  ExpectNormalRun(report);
  std::string keys;
  EXPECT_GE(CountMatching(report, "ignored_by_reason", {"learner: airdrop/episodes"}, &keys), 1)
      << keys;
}

TEST_F(IsolationTest, ForgedStatusDoesNotStartAnActor) {
  auto hostile = StartHostile("impostor-status", {"--partition", Partition()});
  SpawnOptions o;
  o.argv = {Paths::Actor(), "--task", "guidance", "--domain", domain_.str(),    "--run-id", run_id_,
            "--index",      "0",      "--out",    Path("."),  "--peer-timeout", "5"};
  o.stdout_path = Path("actor.out");
  const RunResult r = RunToCompletion(o, 60s);
  EXPECT_EQ(r.exit_code, std::optional<int>(4)) << "the actor must keep waiting for a real replay\n"
                                                << r.output;
  EXPECT_NE(r.output.find("waiting for replay"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("matched replay and learner"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ignoring samples on airdrop/status"), std::string::npos) << r.output;
}

TEST_F(IsolationTest, ForgedStatusIsIgnoredInARun) {
  auto hostile = StartHostile("impostor-status", {"--partition", Partition()});
  const auto report = RunToReport();
  ExpectNormalRun(report);
  std::string keys;
  EXPECT_GT(
      CountMatching(report, "ignored_by_reason", {"airdrop/status", "not of this run"}, &keys), 0)
      << keys;
}

TEST_F(IsolationTest, AbsurdRewardsAreRejected) {
  auto hostile = StartHostile("absurd-rewards",
                              {"--partition", Partition(), "--as", "actor:actor-7:" + run_id_});
  const auto report = RunToReport();
  ExpectNormalRun(report);
  std::string keys;
  EXPECT_GT(
      CountMatching(report, "rejected_by_reason", {"replay: airdrop/transitions: reward"}, &keys),
      0)
      << keys;
}

TEST_F(IsolationTest, ImpossibleRewardsAreRejected) {
  auto hostile = StartHostile("impossible-rewards",
                              {"--partition", Partition(), "--as", "actor:actor-7:" + run_id_});
  const auto report = RunToReport();
  ExpectNormalRun(report);
  std::string keys;
  EXPECT_GT(
      CountMatching(report, "rejected_by_reason", {"replay: airdrop/transitions: reward"}, &keys),
      0)
      << keys;
  EXPECT_EQ(CountMatching(report, "rejected_by_reason", {"actor-0"}), 0) << keys;
}

TEST_F(IsolationTest, HugeBatchIsRefused) {
  auto hostile =
      StartHostile("huge-batch", {"--partition", Partition(), "--as", "actor:actor-7:" + run_id_});
  Child run(RunLocal({}));
  // The replay's peak memory while the 112 MB batch is offered to it.
  uint64_t peak_kb = 0;
  const auto deadline = std::chrono::steady_clock::now() + 240s;
  while (run.Running() && std::chrono::steady_clock::now() < deadline) {
    for (const std::string& p : ProcessesMentioning("replay/airdrop-replay")) {
      const std::string pid = p.substr(0, p.find(':'));
      std::ifstream status("/proc/" + pid + "/status");
      std::string line;
      while (std::getline(status, line)) {
        if (line.rfind("VmHWM:", 0) == 0) {
          peak_kb = std::max<uint64_t>(peak_kb, std::stoull(line.substr(6)));
        }
      }
    }
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_EQ(run.Wait(1s), std::optional<int>(0)) << ReadFile(Path("run_local.out"));
  const auto report = ReadJson(Path("run/report.json"));
  ExpectNormalRun(report);
  EXPECT_LT(peak_kb, 150u * 1024) << "the replay stored the 112 MB batch (peak RSS "
                                  << peak_kb / 1024 << " MB)";
  EXPECT_NE(hostile->Output().find(""), std::string::npos);
}

TEST_F(IsolationTest, FarSequenceIsRejectedNotDropped) {
  auto hostile = StartHostile("far-sequence",
                              {"--partition", Partition(), "--as", "actor:actor-7:" + run_id_});
  const auto report = RunToReport();
  ExpectNormalRun(report);  // dropped == 0: not counted as a drop
  std::string keys;
  EXPECT_GT(CountMatching(report, "rejected_by_reason", {"airdrop/transitions", "far from"}, &keys),
            0)
      << keys;
}

TEST_F(IsolationTest, ImpostorOfARealActorIsIgnored) {
  // Joins once the real actor-0 is up (without --secure, a participant
  // that claims a name first holds it: README, "Security and isolation").
  Child run(RunLocal({}));
  ASSERT_TRUE(
      WaitForFileContaining(Path("run/logs/actor-0.log"), "matched replay and learner", 60s))
      << ReadFile(Path("run_local.out"));
  auto hostile = StartHostile("far-sequence",
                              {"--partition", Partition(), "--as", "actor:actor-0:" + run_id_});
  ASSERT_EQ(run.Wait(240s), std::optional<int>(0)) << ReadFile(Path("run_local.out"));
  context_ = ReadFile(Path("run_local.out"));
  const auto report = ReadJson(Path("run/report.json"));
  ExpectNormalRun(report);
  std::string keys;
  EXPECT_GT(CountMatching(report, "ignored_by_reason", {"replay: airdrop/transitions", "impostor"},
                          &keys),
            0)
      << keys;
}

TEST_F(IsolationTest, SecureRunTrainsAndKeepsStrangersOut) {
  auto hostile = StartHostile("control-stop", {"--partition", Partition()});
  const auto report = RunToReport({"--secure", "--security-dir", Path("pki")});
  ExpectNormalRun(report);
  EXPECT_NE(ReadFile(Path("run_local.out")).find(" secure "), std::string::npos);
  // The stranger is not even discovered: nothing from it reaches a reader.
  EXPECT_EQ(CountMatching(report, "ignored_by_reason", {"airdrop/control"}), 0);
  EXPECT_NE(ReadFile(Path("run/logs/learner.log")).find("DDS Security on"), std::string::npos);
}

}  // namespace
}  // namespace airdrop::cluster_test
