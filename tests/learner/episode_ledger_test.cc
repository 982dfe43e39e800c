#include "learner/episode_ledger.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace airdrop {
namespace {

constexpr uint64_t kActor = 0xA1, kOtherActor = 0xB1;

EpisodeLimits Limits() {
  return EpisodeLimits{.max_steps = 100, .reward_lo = -2, .reward_hi = 1, .envs_per_actor = 8};
}

EpisodeReport Episode(uint64_t number, uint64_t incarnation = kActor) {
  return EpisodeReport{.incarnation = incarnation,
                       .actor_episode = number,
                       .steps = 10,
                       .win = true,
                       .out_of_bounds = false,
                       .total_reward = 5};
}

TEST(EpisodeLedgerTest, VerdictTextsAreTheReportKeys) {
  EXPECT_STREQ(VerdictText(EpisodeVerdict::kStepsOutOfRange), "steps outside [1, env.max_steps]");
  EXPECT_STREQ(VerdictText(EpisodeVerdict::kWonAndOutOfBounds), "both won and out of bounds");
  EXPECT_STREQ(VerdictText(EpisodeVerdict::kRewardOutOfBounds),
               "total reward outside the bound of the reward configuration");
  EXPECT_STREQ(VerdictText(EpisodeVerdict::kFarFromNewest),
               "episode number far from the newest one");
}

TEST(EpisodeLedgerTest, AcceptsAnEpisodeWithinTheBounds) {
  EpisodeLedger ledger(Limits());
  EXPECT_EQ(ledger.Admit(Episode(0)), EpisodeVerdict::kAccepted);
  EXPECT_EQ(ledger.Admit(Episode(1)), EpisodeVerdict::kAccepted);
  EXPECT_EQ(ledger.newest(kActor), 1u);
  EXPECT_EQ(ledger.rejected(), 0u);
}

TEST(EpisodeLedgerTest, RejectsStepsOutsideOneToMaxSteps) {
  EpisodeLedger ledger(Limits());
  EpisodeReport none = Episode(0), too_long = Episode(1), longest = Episode(2);
  none.steps = 0;
  too_long.steps = 101;
  longest.steps = 100;
  EXPECT_EQ(ledger.Admit(none), EpisodeVerdict::kStepsOutOfRange);
  EXPECT_EQ(ledger.Admit(too_long), EpisodeVerdict::kStepsOutOfRange);
  EXPECT_EQ(ledger.Admit(longest), EpisodeVerdict::kAccepted);
  EXPECT_EQ(ledger.rejected(EpisodeVerdict::kStepsOutOfRange), 2u);
}

TEST(EpisodeLedgerTest, RejectsAnEpisodeBothWonAndOutOfBounds) {
  EpisodeLedger ledger(Limits());
  EpisodeReport e = Episode(0);
  e.out_of_bounds = true;
  EXPECT_EQ(ledger.Admit(e), EpisodeVerdict::kWonAndOutOfBounds);
  e.win = false;
  EXPECT_EQ(ledger.Admit(e), EpisodeVerdict::kAccepted);
}

TEST(EpisodeLedgerTest, RejectsATotalRewardOutsideTheBounds) {
  EpisodeLedger ledger(Limits());
  // 10 steps of rewards in [-2, 1]: totals in [-20, 10].
  EpisodeReport high = Episode(0), low = Episode(1), nan = Episode(2);
  high.total_reward = 10.5f;
  low.total_reward = -20.5f;
  nan.total_reward = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(ledger.Admit(high), EpisodeVerdict::kRewardOutOfBounds);
  EXPECT_EQ(ledger.Admit(low), EpisodeVerdict::kRewardOutOfBounds);
  EXPECT_EQ(ledger.Admit(nan), EpisodeVerdict::kRewardOutOfBounds);
  high.total_reward = 10;
  low.total_reward = -20;
  EXPECT_EQ(ledger.Admit(high), EpisodeVerdict::kAccepted);
  EXPECT_EQ(ledger.Admit(low), EpisodeVerdict::kAccepted);
}

TEST(EpisodeLedgerTest, BoundsOfTheTotalIncludeZeroWhateverTheRewardBounds) {
  EpisodeLedger ledger(EpisodeLimits{.max_steps = 100, .reward_lo = 1, .reward_hi = 2});
  EpisodeReport e = Episode(0);
  e.total_reward = 0;
  EXPECT_EQ(ledger.Admit(e), EpisodeVerdict::kAccepted);
}

TEST(EpisodeLedgerTest, RejectsAnEpisodeNumberFarBeyondTheNewest) {
  EpisodeLedger ledger(Limits());
  ASSERT_EQ(ledger.Admit(Episode(100)), EpisodeVerdict::kAccepted);
  EXPECT_EQ(ledger.Admit(Episode(100 + 4096 + 8 + 1)), EpisodeVerdict::kFarFromNewest);
  EXPECT_EQ(ledger.newest(kActor), 100u) << "a rejected number does not move the newest";
  EXPECT_EQ(ledger.Admit(Episode(100 + 4096 + 8)), EpisodeVerdict::kAccepted);
  EXPECT_EQ(ledger.rejected(EpisodeVerdict::kFarFromNewest), 1u);
}

TEST(EpisodeLedgerTest, AcceptsOutOfOrderEpisodesOfAVectorisedActor) {
  EpisodeLedger ledger(Limits());
  for (uint64_t n : {3, 1, 7, 0, 2, 6, 5, 4}) {
    EXPECT_EQ(ledger.Admit(Episode(n)), EpisodeVerdict::kAccepted) << "episode " << n;
  }
  EXPECT_EQ(ledger.newest(kActor), 7u);
  EXPECT_EQ(ledger.rejected(), 0u);
}

TEST(EpisodeLedgerTest, KeepsTheNewestPerActorIncarnation) {
  EpisodeLedger ledger(Limits());
  ASSERT_EQ(ledger.Admit(Episode(5000)), EpisodeVerdict::kFarFromNewest);
  ASSERT_EQ(ledger.Admit(Episode(4000)), EpisodeVerdict::kAccepted);
  EXPECT_EQ(ledger.Admit(Episode(5000)), EpisodeVerdict::kAccepted);
  EXPECT_EQ(ledger.Admit(Episode(5000, kOtherActor)), EpisodeVerdict::kFarFromNewest)
      << "a restarted actor's episodes start again from its own newest";
  EXPECT_EQ(ledger.newest(kOtherActor), 0u);
}

TEST(EpisodeLedgerTest, CountsRejectionsByVerdict) {
  EpisodeLedger ledger(Limits());
  EpisodeReport bad_steps = Episode(0), bad_reward = Episode(1);
  bad_steps.steps = 0;
  bad_reward.total_reward = 1000;
  ledger.Admit(bad_steps);
  ledger.Admit(bad_reward);
  ledger.Admit(bad_reward);
  ledger.Admit(Episode(2));
  EXPECT_EQ(ledger.rejected(), 3u);
  EXPECT_EQ(ledger.rejected(EpisodeVerdict::kStepsOutOfRange), 1u);
  EXPECT_EQ(ledger.rejected(EpisodeVerdict::kRewardOutOfBounds), 2u);
  EXPECT_EQ(ledger.rejected(EpisodeVerdict::kWonAndOutOfBounds), 0u);
}

}  // namespace
}  // namespace airdrop
