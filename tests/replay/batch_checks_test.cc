#include "replay/batch_checks.h"

#include <gtest/gtest.h>

#include <limits>

namespace airdrop::replay {
namespace {

constexpr size_t kDim = 3;

BatchLimits Limits() {
  return BatchLimits{.task = 1,
                     .max_transitions = 8,
                     .state_dim = kDim,
                     .obs_lo = {-1, -1, 0},
                     .obs_hi = {1, 1, 10},
                     .reward_lo = -2,
                     .reward_hi = 5};
}

// A valid batch of `n` transitions that owns its arrays.
struct Batch {
  explicit Batch(size_t n)
      : count(n),
        states(n * kDim, 0.5f),
        next_states(n * kDim, 0.5f),
        actions(n, 0.0f),
        rewards(n, 1.0f),
        terminals(n, 0) {}

  BatchContent content() const {
    return BatchContent{task,    count,       state_dim,  states,   actions,
                        rewards, next_states, priorities, terminals};
  }

  uint32_t task = 1;
  uint64_t count;
  uint32_t state_dim = kDim;
  std::vector<float> states, next_states, actions, rewards, priorities;
  std::vector<uint8_t> terminals;
};

BatchCheck Check(const Batch& b) {
  BatchCheck shape = CheckBatchShape(b.content(), Limits());
  return shape.ok() ? CheckBatchContent(b.content(), Limits()) : shape;
}

TEST(BatchChecksTest, AcceptsAValidBatch) {
  Batch b(4);
  b.priorities = {0, 1, 2, 3};
  const BatchCheck c = Check(b);
  EXPECT_TRUE(c.ok()) << c.message();
  EXPECT_EQ(c.fault, BatchFault::kNone);
}

TEST(BatchChecksTest, RejectsTheWrongTaskNamingIt) {
  Batch b(4);
  b.task = 7;
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kWrongTask);
  EXPECT_EQ(c.key, "unknown or wrong task 7");
  EXPECT_EQ(c.message(), "unknown or wrong task 7");
}

TEST(BatchChecksTest, RejectsABatchLargerThanTheLimit) {
  Batch b(9);
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kTooLarge);
  EXPECT_EQ(c.key, "batch larger than replay.max_batch_transitions");
  EXPECT_EQ(c.message(), "batch larger than replay.max_batch_transitions: 9 > 8 transitions");
}

TEST(BatchChecksTest, RejectsMoreRewardsThanTheLimitWhateverTheCount) {
  Batch b(4);
  b.rewards.resize(12, 1.0f);
  EXPECT_EQ(Check(b).fault, BatchFault::kTooLarge);
}

TEST(BatchChecksTest, RejectsTheWrongStateDim) {
  Batch b(4);
  b.state_dim = 4;
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kWrongStateDim);
  EXPECT_EQ(c.key, "state_dim 4 != 3");
}

TEST(BatchChecksTest, RejectsAnEmptyBatch) {
  const BatchCheck c = Check(Batch(0));
  EXPECT_EQ(c.fault, BatchFault::kEmpty);
  EXPECT_EQ(c.key, "empty batch");
}

TEST(BatchChecksTest, RejectsArraysShorterThanTheCount) {
  Batch b(4);
  b.actions.pop_back();
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kArrayLengths);
  EXPECT_EQ(c.key, "array lengths do not match count 4");
}

TEST(BatchChecksTest, RejectsPrioritiesOfTheWrongLength) {
  Batch b(4);
  b.priorities = {1, 1};
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kPrioritiesLength);
  EXPECT_EQ(c.key, "priorities length does not match count");
}

TEST(BatchChecksTest, RejectsATerminalFlagOtherThanZeroOrOne) {
  Batch b(4);
  b.terminals[2] = 2;
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kTerminalFlag);
  EXPECT_EQ(c.key, "terminal flag not 0/1");
}

TEST(BatchChecksTest, RejectsANanNamingTheArrayAndIndex) {
  Batch b(4);
  b.rewards[3] = std::numeric_limits<float>::quiet_NaN();
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kNotFinite);
  EXPECT_EQ(c.key, "rewards[3] is nan");
}

TEST(BatchChecksTest, RejectsAnInfinityInTheNextStates) {
  Batch b(4);
  b.next_states[5] = std::numeric_limits<float>::infinity();
  b.actions[0] = std::numeric_limits<float>::quiet_NaN();
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kNotFinite);
  EXPECT_EQ(c.key, "next_states[5] is inf") << "states and next states are checked first";
}

TEST(BatchChecksTest, RejectsANegativePriority) {
  Batch b(4);
  b.priorities = {1, 1, -0.5f, 1};
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kBadPriority);
  EXPECT_EQ(c.key, "priorities[2] is not a finite non-negative value");
}

TEST(BatchChecksTest, RejectsAStateOutsideTheObservationBounds) {
  Batch b(4);
  b.states[2 * kDim + 2] = 11;
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kStateOutOfBounds);
  EXPECT_EQ(c.key, "state outside the observation bounds");
  EXPECT_EQ(c.message(),
            "state outside the observation bounds: states component 2 = 11.000000 not in "
            "[0.000000, 10.000000]");
}

TEST(BatchChecksTest, RejectsANextStateOutsideTheObservationBounds) {
  Batch b(4);
  b.next_states[1] = -1.5f;
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kStateOutOfBounds);
  EXPECT_EQ(c.detail, "next_states component 1 = -1.500000 not in [-1.000000, 1.000000]");
}

TEST(BatchChecksTest, RejectsAnActionOutsideMinusOneToOne) {
  Batch b(4);
  b.actions[1] = 1.25f;
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kActionOutOfBounds);
  EXPECT_EQ(c.message(), "action outside [-1, 1]: 1.250000");
}

TEST(BatchChecksTest, RejectsARewardOutsideTheBound) {
  Batch b(4);
  b.rewards[0] = 6;
  const BatchCheck c = Check(b);
  EXPECT_EQ(c.fault, BatchFault::kRewardOutOfBounds);
  EXPECT_EQ(c.key, "reward outside the bound of the reward configuration");
  EXPECT_EQ(c.detail, "6.000000 not in [-2.000000, 5.000000]");
}

TEST(BatchChecksTest, ValuesAreCheckedBeforeBounds) {
  Batch b(4);
  b.rewards[0] = 6;
  b.rewards[1] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(Check(b).fault, BatchFault::kNotFinite);
}

TEST(BatchChecksTest, MalformedBatchClaimsNoMoreTransitionsThanItCarries) {
  Batch b(4);
  b.count = 6;  // claims 6, carries 4
  const BatchCheck shape = CheckBatchShape(b.content(), Limits());
  ASSERT_EQ(shape.fault, BatchFault::kArrayLengths);
  EXPECT_EQ(TransitionsClaimed(b.content(), shape), 4u);
  b.count = 2;
  EXPECT_EQ(TransitionsClaimed(b.content(), CheckBatchShape(b.content(), Limits())), 2u);
  const Batch good(4);
  EXPECT_EQ(TransitionsClaimed(good.content(), CheckBatchShape(good.content(), Limits())), 4u);
}

}  // namespace
}  // namespace airdrop::replay
