// End-to-end learning on the core, in one process, over several training
// seeds. Each test trains one configuration on seeds 1-5 with the task's
// full budget, evaluates each policy on the 1000 Monte-Carlo test episodes
// (spec §5), and asserts two things:
//   - the median win rate over the seeds is at least the paper's figure for
//     that algorithm (Tables 5 and 9), and
//   - no seed is below a floor, or for the paper's final-policy PER-DDPG, at
//     most one: that algorithm is known to collapse on some seeds
//     (README, "Results": 1 of 5 cluster seeds on guidance).
// Runs are deterministic for a given build, but the build uses
// -march=native, so another CPU may change each seed's outcome; the margins
// printed with each result (median - paper, lowest - floor) say how much
// room there is. Measured here (2026-12-16): every seed of every test
// reaches 98.6 % (turn round) or 98.7 % (guidance), margins 1.9-5.7 points
// over the paper and 3.6-8.6 points over the floor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <future>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "learner/local_trainer.h"

namespace airdrop {
namespace {

constexpr int kSeeds = 5;

double TrainAndEvaluate(config::Task task, uint64_t seed, std::vector<std::string> overrides) {
  overrides.push_back("seed=" + std::to_string(seed));
  auto cfg = config::BuildConfig("", task, overrides);
  if (!cfg.ok()) {
    ADD_FAILURE() << cfg.status().message();
    return -1;
  }
  auto trainer = LocalTrainer::Create(*cfg, "");
  if (!trainer.ok()) {
    ADD_FAILURE() << trainer.status().message();
    return -1;
  }
  auto summary = trainer.value()->Run(nullptr);
  if (!summary.ok()) {
    ADD_FAILURE() << summary.status().message();
    return -1;
  }
  EXPECT_EQ(summary->episodes, static_cast<uint64_t>(cfg->schedule().episodes()));
  EXPECT_EQ(summary->eval.episodes, 1000);
  return summary->eval.win_rate;
}

struct Expectation {
  double paper;       // the paper's win rate for this algorithm and task
  double floor;       // no seed (beyond `allowed_below`) may end below this
  int allowed_below;  // seeds allowed under the floor
};

// Trains seeds 1..kSeeds two at a time (the trainers share nothing) and
// checks the median and the floor.
void ExpectOverSeeds(config::Task task, const std::vector<std::string>& overrides,
                     const Expectation& e) {
  std::vector<double> rates(kSeeds);
  for (int first = 0; first < kSeeds; first += 2) {
    std::vector<std::future<double>> runs;
    for (int i = first; i < std::min(first + 2, kSeeds); ++i) {
      runs.push_back(std::async(std::launch::async, TrainAndEvaluate, task,
                                static_cast<uint64_t>(i + 1), overrides));
    }
    for (size_t j = 0; j < runs.size(); ++j) rates[static_cast<size_t>(first) + j] = runs[j].get();
  }
  std::vector<double> sorted = rates;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[kSeeds / 2];
  const int below = static_cast<int>(
      std::count_if(rates.begin(), rates.end(), [&](double r) { return r < e.floor; }));
  std::string per_seed;
  for (int i = 0; i < kSeeds; ++i) {
    char text[48];
    std::snprintf(text, sizeof(text), "%sseed %d %.1f %%", i ? ", " : "", i + 1,
                  100 * rates[static_cast<size_t>(i)]);
    per_seed += text;
  }
  const double lowest_counted = sorted[static_cast<size_t>(e.allowed_below)];
  std::printf(
      "[learning] %s: %s; median %.1f %% (paper %.1f %%, margin %+.1f points); "
      "%d below the floor %.0f %% (allowed %d; margin of the lowest counted seed %+.1f points)\n",
      config::TaskName(task).c_str(), per_seed.c_str(), 100 * median, 100 * e.paper,
      100 * (median - e.paper), below, 100 * e.floor, e.allowed_below,
      100 * (lowest_counted - e.floor));
  EXPECT_GE(median, e.paper) << per_seed;
  EXPECT_LE(below, e.allowed_below) << per_seed;
}

// The paper's PER-DDPG: final policy, one critic.
const std::vector<std::string> kPaper = {"schedule.keep_best_policy=false",
                                         "agent.twin_critics=false"};

TEST(Learning, PaperPerDdpgTurnRoundMedianOfFiveSeedsReachesThePaper) {
  ExpectOverSeeds(config::TURN_ROUND, kPaper, {0.953, 0.90, 1});  // Table 5
}

TEST(Learning, PaperUerDdpgTurnRoundMedianOfFiveSeedsReachesThePaper) {
  std::vector<std::string> uer = kPaper;
  uer.push_back("replay.prioritized=false");
  ExpectOverSeeds(config::TURN_ROUND, uer, {0.929, 0.90, 1});  // Table 5, UER-DDPG
}

TEST(Learning, PaperPerDdpgGuidanceMedianOfFiveSeedsReachesThePaper) {
  ExpectOverSeeds(config::GUIDANCE, kPaper, {0.968, 0.90, 1});  // Table 9
}

// The default configuration (best validated policy; twin critics on
// guidance) claims more: no seed may fall below 95 %.
TEST(Learning, DefaultConfigurationTurnRoundBeatsThePaperOnEverySeed) {
  ExpectOverSeeds(config::TURN_ROUND, {}, {0.953, 0.95, 0});
}

TEST(Learning, DefaultConfigurationGuidanceBeatsThePaperOnEverySeed) {
  ExpectOverSeeds(config::GUIDANCE, {}, {0.968, 0.95, 0});
}

}  // namespace
}  // namespace airdrop
