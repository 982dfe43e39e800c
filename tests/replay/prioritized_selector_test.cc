#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "common/base/random.h"
#include "replay/selectors/prioritized.h"
#include "tests/replay/chi_square.h"

namespace airdrop::replay {
namespace {

TEST(PrioritizedSelectorTest, TracksSizeThroughInsertAndDelete) {
  PrioritizedSelector selector(4);
  EXPECT_EQ(selector.Capacity(), 4u);
  EXPECT_EQ(selector.Size(), 0u);
  EXPECT_EQ(selector.MinProbability(), 0.0);
  selector.Insert(2, 1.0);
  selector.Insert(0, 3.0);
  EXPECT_EQ(selector.Size(), 2u);
  selector.Delete(2);
  EXPECT_EQ(selector.Size(), 1u);
  EXPECT_DOUBLE_EQ(selector.MinProbability(), 1.0);
}

TEST(PrioritizedSelectorTest, ReturnsProbabilityProportionalToPriority) {
  PrioritizedSelector selector(3);
  selector.Insert(0, 1.0);
  selector.Insert(1, 3.0);
  selector.Insert(2, 4.0);
  EXPECT_DOUBLE_EQ(selector.MinProbability(), 1.0 / 8.0);
  Rng rng(1);
  std::vector<std::size_t> slots(32);
  std::vector<double> probabilities(32);
  selector.Sample(rng, slots, probabilities);
  const double expected[] = {1.0 / 8.0, 3.0 / 8.0, 4.0 / 8.0};
  for (std::size_t i = 0; i < slots.size(); ++i) {
    ASSERT_LT(slots[i], 3u);
    EXPECT_DOUBLE_EQ(probabilities[i], expected[slots[i]]);
  }
}

// Stratification: with equal priorities and as many draws as slots, each of
// the n segments holds exactly one slot, so every slot comes back once.
// Independent draws would repeat a slot with probability 1 - 8!/8^8 > 99%.
TEST(PrioritizedSelectorTest, StratifiedSamplingDrawsOnePerSegment) {
  constexpr std::size_t kSlots = 8;
  PrioritizedSelector selector(kSlots);
  for (std::size_t slot = 0; slot < kSlots; ++slot) {
    selector.Insert(slot, 2.0);
  }
  Rng rng(42);
  std::vector<std::size_t> slots(kSlots);
  std::vector<double> probabilities(kSlots);
  for (int trial = 0; trial < 100; ++trial) {
    selector.Sample(rng, slots, probabilities);
    for (std::size_t i = 0; i < kSlots; ++i) {
      ASSERT_EQ(slots[i], i);
    }
  }
}

// 20 slots with priorities 1..20; batches of 64 (stratified), 3000 batches;
// the per-slot frequencies match p_i / sum p (chi-square, 19 df, p = 1e-3).
TEST(PrioritizedSelectorTest, SampledFrequenciesMatchPriorities) {
  constexpr std::size_t kSlots = 20;
  PrioritizedSelector selector(kSlots);
  std::vector<double> expected(kSlots);
  for (std::size_t slot = 0; slot < kSlots; ++slot) {
    selector.Insert(slot, static_cast<double>(slot + 1));
    expected[slot] = static_cast<double>(slot + 1) / 210.0;
  }
  Rng rng(8);
  std::vector<std::size_t> slots(64);
  std::vector<double> probabilities(64);
  std::vector<std::uint64_t> counts(kSlots, 0);
  for (int batch = 0; batch < 3000; ++batch) {
    selector.Sample(rng, slots, probabilities);
    for (std::size_t slot : slots) {
      ++counts[slot];
    }
  }
  EXPECT_LT(testing::ChiSquareStatistic(counts, expected), testing::kChiSquare999Df19);
}

TEST(PrioritizedSelectorTest, UpdateAndDeleteChangeWhatIsSampled) {
  PrioritizedSelector selector(5);
  for (std::size_t slot = 0; slot < 5; ++slot) {
    selector.Insert(slot, 1.0);
  }
  selector.Update(1, 0.0);  // in use, but never drawn
  selector.Delete(3);
  selector.Update(4, 5.0);
  Rng rng(9);
  std::vector<std::size_t> slots(1000);
  std::vector<double> probabilities(1000);
  selector.Sample(rng, slots, probabilities);
  std::vector<int> counts(5, 0);
  for (std::size_t slot : slots) {
    ++counts[slot];
  }
  EXPECT_EQ(counts[1], 0);
  EXPECT_EQ(counts[3], 0);
  EXPECT_GT(counts[4], 600);                  // 5 / 7 of the mass
  EXPECT_EQ(selector.MinProbability(), 0.0);  // slot 1 is in use with priority 0
}

TEST(PrioritizedSelectorDeathTest, RejectsContractViolations) {
  PrioritizedSelector selector(2);
  selector.Insert(0, 1.0);
  EXPECT_DEATH(selector.Insert(0, 1.0), "CHECK failed");
  EXPECT_DEATH(selector.Update(1, 1.0), "CHECK failed");
  EXPECT_DEATH(selector.Delete(1), "CHECK failed");
  EXPECT_DEATH(selector.Insert(2, 1.0), "CHECK failed");
}

}  // namespace
}  // namespace airdrop::replay
