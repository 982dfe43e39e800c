#include "replay/sum_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "common/base/random.h"
#include "tests/replay/chi_square.h"

namespace airdrop::replay {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Exact-enough reference: Kahan summation in long double.
long double ReferenceTotal(const SumTree& tree) {
  long double sum = 0.0L;
  long double compensation = 0.0L;
  for (std::size_t i = 0; i < tree.capacity(); ++i) {
    const long double y = static_cast<long double>(tree.Get(i)) - compensation;
    const long double t = sum + y;
    compensation = (t - sum) - y;
    sum = t;
  }
  return sum;
}

TEST(SumTreeTest, StartsEmpty) {
  SumTree tree(10);
  EXPECT_EQ(tree.capacity(), 10u);
  EXPECT_EQ(tree.Total(), 0.0);
  EXPECT_EQ(tree.Min(), kInfinity);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_FALSE(tree.InUse(i));
    EXPECT_EQ(tree.Get(i), 0.0);
  }
}

TEST(SumTreeTest, SetUpdatesTotalAndGet) {
  SumTree tree(5);
  tree.Set(0, 1.0);
  tree.Set(3, 2.5);
  EXPECT_DOUBLE_EQ(tree.Total(), 3.5);
  EXPECT_EQ(tree.Get(3), 2.5);
  tree.Set(3, 0.5);  // an update replaces, it does not add
  EXPECT_DOUBLE_EQ(tree.Total(), 1.5);
  tree.Clear(0);
  EXPECT_DOUBLE_EQ(tree.Total(), 0.5);
  EXPECT_FALSE(tree.InUse(0));
  EXPECT_TRUE(tree.InUse(3));
}

// Every leaf of trees whose capacities are not powers of two (nor of 8) is
// reachable, at its exact cumulative boundary and in its middle. Integer
// priorities make the cumulative sums exact.
TEST(SumTreeTest, FindsEveryLeafForAnyCapacity) {
  for (std::size_t capacity : {1, 2, 7, 8, 9, 63, 64, 65, 513, 1000, 4097}) {
    SumTree tree(capacity);
    std::vector<double> priorities(capacity);
    for (std::size_t i = 0; i < capacity; ++i) {
      priorities[i] = static_cast<double>(1 + (i * 7919) % 13);
      tree.Set(i, priorities[i]);
    }
    double before = 0.0;
    for (std::size_t i = 0; i < capacity; ++i) {
      ASSERT_EQ(tree.Find(before), i) << "capacity " << capacity;
      ASSERT_EQ(tree.Find(before + 0.5 * priorities[i]), i) << "capacity " << capacity;
      before += priorities[i];
    }
    EXPECT_EQ(tree.Total(), before) << "capacity " << capacity;
  }
}

TEST(SumTreeTest, FindSkipsZeroPriorityLeavesAtBoundaries) {
  SumTree tree(6);
  const double priorities[] = {0.0, 5.0, 0.0, 0.0, 3.0, 0.0};
  for (std::size_t i = 0; i < 6; ++i) {
    tree.Set(i, priorities[i]);
  }
  EXPECT_EQ(tree.Find(0.0), 1u);
  EXPECT_EQ(tree.Find(4.999), 1u);
  EXPECT_EQ(tree.Find(5.0), 4u);  // ranges are [lo, hi): 5 starts leaf 4
  EXPECT_EQ(tree.Find(7.999), 4u);
}

TEST(SumTreeTest, FindClampsOutOfRangePrefixes) {
  SumTree tree(20);
  tree.Set(3, 1.0);
  tree.Set(11, 2.0);
  tree.Set(17, 4.0);
  EXPECT_EQ(tree.Find(-1.0), 3u);
  EXPECT_EQ(tree.Find(std::numeric_limits<double>::quiet_NaN()), 3u);
  EXPECT_EQ(tree.Find(tree.Total()), 17u);
  EXPECT_EQ(tree.Find(1e300), 17u);
  EXPECT_EQ(tree.Find(kInfinity), 17u);
}

// Whatever the rounding, Find never returns a leaf of priority 0 while the
// total is > 0: priorities spanning 1e-300 .. 1e10 with many zeros, prefixes
// right up to (and past) the total.
TEST(SumTreeTest, FindNeverReturnsZeroPriorityLeaf) {
  Rng rng(7);
  SumTree tree(777);
  for (std::size_t i = 0; i < tree.capacity(); ++i) {
    const double u = rng.Uniform();
    const double priority = u < 0.6 ? 0.0 : std::pow(10.0, rng.Uniform(-300.0, 10.0));
    tree.Set(i, priority);
  }
  const double total = tree.Total();
  ASSERT_GT(total, 0.0);
  const double edges[] = {0.0, std::nextafter(total, 0.0), total, std::nextafter(total, kInfinity)};
  for (double prefix : edges) {
    EXPECT_GT(tree.Get(tree.Find(prefix)), 0.0) << prefix;
  }
  for (int i = 0; i < 100000; ++i) {
    const double prefix = rng.Uniform() * total * 1.000001;
    ASSERT_GT(tree.Get(tree.Find(prefix)), 0.0) << prefix;
  }
}

// Against a linear scan of the cumulative sums, with random real priorities:
// the same leaf, except within rounding of a boundary.
TEST(SumTreeTest, FindMatchesLinearScan) {
  Rng rng(5);
  constexpr std::size_t kCapacity = 5000;
  SumTree tree(kCapacity);
  std::vector<double> cumulative(kCapacity);
  double running = 0.0;
  for (std::size_t i = 0; i < kCapacity; ++i) {
    const double priority = rng.Uniform() < 0.2 ? 0.0 : rng.Uniform();
    tree.Set(i, priority);
    running += priority;
    cumulative[i] = running;
  }
  for (int draw = 0; draw < 20000; ++draw) {
    const double prefix = rng.Uniform() * running;
    const std::size_t expected =
        std::upper_bound(cumulative.begin(), cumulative.end(), prefix) - cumulative.begin();
    const std::size_t found = tree.Find(prefix);
    if (found != expected) {
      const double boundary = cumulative[std::min(found, expected)];
      ASSERT_NEAR(prefix, boundary, 1e-12 * running)
          << "found " << found << " expected " << expected;
    }
  }
}

TEST(SumTreeTest, FindManyMatchesFind) {
  Rng rng(3);
  for (std::size_t capacity : {5, 1000, 100003}) {
    SumTree tree(capacity);
    for (std::size_t i = 0; i < capacity; ++i) {
      tree.Set(i, rng.Uniform() < 0.3 ? 0.0 : rng.Uniform());
    }
    std::vector<double> prefixes(150);  // more than one internal group of 64
    for (double& prefix : prefixes) {
      prefix = rng.Uniform(-0.1, 1.1) * tree.Total();
    }
    std::vector<std::size_t> leaves(prefixes.size());
    tree.FindMany(prefixes, leaves);
    for (std::size_t i = 0; i < prefixes.size(); ++i) {
      ASSERT_EQ(leaves[i], tree.Find(prefixes[i])) << "capacity " << capacity << " i " << i;
    }
  }
}

// Inverse-CDF sampling with uniform prefixes draws leaf i with probability
// p_i / total. 50 leaves with priorities q_i^0.5 (alpha = 0.5), 200000
// independent draws, chi-square with 49 degrees of freedom at p = 1e-3.
TEST(SumTreeTest, SampledFrequenciesMatchPriorities) {
  constexpr std::size_t kLeaves = 50;
  constexpr int kDraws = 200000;
  constexpr double kAlpha = 0.5;
  Rng rng(2024);
  SumTree tree(kLeaves);
  std::vector<double> expected(kLeaves);
  double total = 0.0;
  for (std::size_t i = 0; i < kLeaves; ++i) {
    const double raw_priority = 0.05 + 3.0 * rng.Uniform();
    expected[i] = std::pow(raw_priority, kAlpha);
    total += expected[i];
    tree.Set(i, expected[i]);
  }
  for (double& probability : expected) {
    probability /= total;
  }
  std::vector<std::uint64_t> counts(kLeaves, 0);
  for (int draw = 0; draw < kDraws; ++draw) {
    ++counts[tree.Find(rng.Uniform() * tree.Total())];
  }
  EXPECT_LT(testing::ChiSquareStatistic(counts, expected), testing::kChiSquare999Df49);
}

TEST(SumTreeTest, MinTracksLeavesInUse) {
  SumTree tree(100);
  tree.Set(10, 5.0);
  tree.Set(50, 2.0);
  tree.Set(99, 3.0);
  EXPECT_EQ(tree.Min(), 2.0);
  tree.Clear(50);
  EXPECT_EQ(tree.Min(), 3.0);
  tree.Set(99, 7.0);
  EXPECT_EQ(tree.Min(), 5.0);
  tree.Set(0, 0.0);  // in use with priority 0: counts for the minimum
  EXPECT_EQ(tree.Min(), 0.0);
  EXPECT_TRUE(tree.InUse(0));
  tree.Clear(0);
  tree.Clear(10);
  tree.Clear(99);
  EXPECT_EQ(tree.Min(), kInfinity);
  EXPECT_EQ(tree.Total(), 0.0);
}

TEST(SumTreeTest, MinMatchesBruteForceUnderRandomUpdates) {
  Rng rng(11);
  constexpr std::size_t kCapacity = 300;
  SumTree tree(kCapacity);
  std::vector<double> value(kCapacity, kInfinity);  // +inf = unused
  for (int step = 0; step < 20000; ++step) {
    const std::size_t index = rng.UniformInt(kCapacity);
    if (rng.Uniform() < 0.3) {
      tree.Clear(index);
      value[index] = kInfinity;
    } else {
      value[index] = rng.Uniform();
      tree.Set(index, value[index]);
    }
    double brute_min = kInfinity;
    for (double v : value) {
      brute_min = std::min(brute_min, v);
    }
    ASSERT_EQ(tree.Min(), brute_min) << "step " << step;
  }
}

// Ancestors are recomputed from their children, so 10^7 updates, some of
// them 1e12 (which a delta-updated total would not forget), leave Total()
// equal to the exact sum of the leaves to 1e-9.
TEST(SumTreeTest, TotalStaysExactAfterTenMillionUpdates) {
  constexpr std::size_t kCapacity = 10007;
  Rng rng(99);
  SumTree tree(kCapacity);
  for (std::size_t i = 0; i < kCapacity; ++i) {
    tree.Set(i, rng.Uniform());
  }
  for (int step = 0; step < 10'000'000; ++step) {
    const double priority = rng.Uniform() < 0.01 ? 1e12 : 2.0 * rng.Uniform();
    tree.Set(rng.UniformInt(kCapacity), priority);
  }
  for (std::size_t i = 0; i < kCapacity; ++i) {
    if (tree.Get(i) > 1e6) {
      tree.Set(i, 2.0 * rng.Uniform());
    }
  }
  const long double exact = ReferenceTotal(tree);
  const double relative_error =
      static_cast<double>(std::fabs((static_cast<long double>(tree.Total()) - exact) / exact));
  EXPECT_LT(relative_error, 1e-9);
}

TEST(SumTreeDeathTest, RejectsNegativeOrNanPriorityAndBadIndex) {
  SumTree tree(4);
  EXPECT_DEATH(tree.Set(0, -1.0), "CHECK failed");
  EXPECT_DEATH(tree.Set(0, std::numeric_limits<double>::quiet_NaN()), "CHECK failed");
  EXPECT_DEATH(tree.Set(4, 1.0), "CHECK failed");
  EXPECT_DEATH(static_cast<void>(tree.Find(0.5)), "CHECK failed");  // total is 0
}

}  // namespace
}  // namespace airdrop::replay
