#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "common/base/random.h"
#include "replay/selectors/uniform.h"
#include "tests/replay/chi_square.h"

namespace airdrop::replay {
namespace {

// Ten slots with wildly different priorities are drawn uniformly
// (chi-square, 9 df, p = 1e-3) and reported with probability 1/10.
TEST(UniformSelectorTest, IgnoresPrioritiesAndSamplesUniformly) {
  constexpr std::size_t kSlots = 10;
  UniformSelector selector(kSlots);
  for (std::size_t slot = 0; slot < kSlots; ++slot) {
    selector.Insert(slot, static_cast<double>(slot * slot * 100));
  }
  EXPECT_DOUBLE_EQ(selector.MinProbability(), 0.1);
  Rng rng(4);
  std::vector<std::size_t> slots(100000);
  std::vector<double> probabilities(slots.size());
  selector.Sample(rng, slots, probabilities);
  std::vector<std::uint64_t> counts(kSlots, 0);
  for (std::size_t i = 0; i < slots.size(); ++i) {
    ++counts[slots[i]];
    ASSERT_EQ(probabilities[i], 0.1);
  }
  const std::vector<double> expected(kSlots, 0.1);
  EXPECT_LT(testing::ChiSquareStatistic(counts, expected), testing::kChiSquare999Df9);
}

TEST(UniformSelectorTest, DeletedSlotsAreNeverSampled) {
  UniformSelector selector(10);
  for (std::size_t slot = 0; slot < 10; ++slot) {
    selector.Insert(slot, 1.0);
  }
  selector.Delete(3);
  selector.Delete(0);  // first of the dense array
  selector.Delete(9);  // last of the dense array
  EXPECT_EQ(selector.Size(), 7u);
  EXPECT_DOUBLE_EQ(selector.MinProbability(), 1.0 / 7.0);
  Rng rng(5);
  std::vector<std::size_t> slots(7000);
  std::vector<double> probabilities(slots.size());
  selector.Sample(rng, slots, probabilities);
  std::vector<int> counts(10, 0);
  for (std::size_t slot : slots) {
    ++counts[slot];
  }
  for (std::size_t slot = 0; slot < 10; ++slot) {
    if (slot == 0 || slot == 3 || slot == 9) {
      EXPECT_EQ(counts[slot], 0) << slot;
    } else {
      EXPECT_GT(counts[slot], 700) << slot;  // expected 1000
    }
  }
  selector.Insert(3, 1.0);  // a freed slot can be reused
  EXPECT_EQ(selector.Size(), 8u);
}

TEST(UniformSelectorDeathTest, RejectsContractViolations) {
  UniformSelector selector(2);
  selector.Insert(0, 1.0);
  EXPECT_DEATH(selector.Insert(0, 1.0), "CHECK failed");
  EXPECT_DEATH(selector.Update(1, 1.0), "CHECK failed");
  EXPECT_DEATH(selector.Delete(1), "CHECK failed");
  EXPECT_DEATH(selector.Insert(1, -1.0), "CHECK failed");
}

}  // namespace
}  // namespace airdrop::replay
