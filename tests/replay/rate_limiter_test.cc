#include "replay/rate_limiter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "common/base/random.h"

namespace airdrop::replay {
namespace {

RateLimiter MakeLimiter(double samples_per_insert, std::uint64_t min_size, double error_buffer) {
  StatusOr<RateLimiter> limiter = RateLimiter::Create(samples_per_insert, min_size, error_buffer);
  EXPECT_TRUE(limiter.ok()) << limiter.status().message();
  return std::move(limiter).value();
}

TEST(RateLimiterTest, CreateRejectsInvalidParameters) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    double samples_per_insert;
    std::uint64_t min_size;
    double error_buffer;
    const char* names;
  };
  const Case cases[] = {
      {0.0, 1, 1.0, "samples_per_insert"}, {-1.0, 1, 1.0, "samples_per_insert"},
      {nan, 1, 1.0, "samples_per_insert"}, {1.0, 0, 1.0, "min_size_to_sample"},
      {1.0, 1, 0.5, "error_buffer"},       {4.0, 1, 3.0, "error_buffer"},
      {1.0, 1, nan, "error_buffer"},       {1.0, 1, -1.0, "error_buffer"},
  };
  for (const Case& c : cases) {
    StatusOr<RateLimiter> limiter =
        RateLimiter::Create(c.samples_per_insert, c.min_size, c.error_buffer);
    ASSERT_FALSE(limiter.ok()) << c.names;
    EXPECT_NE(limiter.status().message().find(std::string("rate_limiter.") + c.names),
              std::string::npos)
        << limiter.status().message();
  }
  EXPECT_TRUE(RateLimiter::Create(4.0, 1, 4.0).ok());
  EXPECT_TRUE(RateLimiter::Create(0.25, 1, 1.0).ok());
}

TEST(RateLimiterTest, WarmUpAdmitsAllInsertsAndNoSamples) {
  RateLimiter limiter = MakeLimiter(1.0, 10, 2.0);
  for (int i = 0; i < 9; ++i) {
    EXPECT_TRUE(limiter.CanInsert(1000));  // even a batch that overshoots
    EXPECT_FALSE(limiter.CanSample(1));
    limiter.Insert(1);
  }
  EXPECT_FALSE(limiter.CanSample(1));
  limiter.Insert(1);
  EXPECT_EQ(limiter.size(), 10u);
  EXPECT_TRUE(limiter.CanSample(1));
}

// samples_per_insert 1, min size 3, error buffer 2: the window for
// diff = inserts - samples is [1, 5], and diff is 3 at the end of warm-up.
TEST(RateLimiterTest, SamplerMayRunOnlyErrorBufferAhead) {
  RateLimiter limiter = MakeLimiter(1.0, 3, 2.0);
  limiter.Insert(3);
  EXPECT_EQ(limiter.min_diff(), 1.0);
  EXPECT_EQ(limiter.max_diff(), 5.0);
  EXPECT_FALSE(limiter.CanSample(3));  // would reach diff 0
  EXPECT_TRUE(limiter.CanSample(2));
  limiter.Sample(1);
  limiter.Sample(1);
  EXPECT_FALSE(limiter.CanSample(1));  // blocked: sampler ahead
  EXPECT_TRUE(limiter.CanInsert(1));
  limiter.Insert(1);
  EXPECT_TRUE(limiter.CanSample(1));
}

TEST(RateLimiterTest, InserterMayRunOnlyErrorBufferAhead) {
  RateLimiter limiter = MakeLimiter(1.0, 3, 2.0);
  limiter.Insert(3);
  EXPECT_TRUE(limiter.CanInsert(2));
  EXPECT_FALSE(limiter.CanInsert(3));  // would reach diff 6 > 5
  limiter.Insert(2);
  EXPECT_FALSE(limiter.CanInsert(1));  // blocked: inserter ahead
  limiter.Sample(1);
  EXPECT_TRUE(limiter.CanInsert(1));
  EXPECT_FALSE(limiter.CanInsert(2));
}

// Ratios other than 1: the window is scaled by samples_per_insert, the
// buffer is not.
TEST(RateLimiterTest, HonoursFractionalAndLargeRatios) {
  RateLimiter two_per_insert = MakeLimiter(2.0, 1, 2.0);  // window [0, 4], diff 2
  two_per_insert.Insert(1);
  EXPECT_TRUE(two_per_insert.CanSample(2));
  EXPECT_FALSE(two_per_insert.CanSample(3));
  EXPECT_TRUE(two_per_insert.CanInsert(1));   // diff 4
  EXPECT_FALSE(two_per_insert.CanInsert(2));  // diff 6

  RateLimiter half_per_insert = MakeLimiter(0.5, 2, 1.0);  // window [0, 2], diff 1
  half_per_insert.Insert(2);
  EXPECT_TRUE(half_per_insert.CanSample(1));
  EXPECT_FALSE(half_per_insert.CanSample(2));
  EXPECT_TRUE(half_per_insert.CanInsert(2));   // diff 2
  EXPECT_FALSE(half_per_insert.CanInsert(3));  // diff 2.5
}

// A greedy scheduler that tries inserts and samples in random order keeps
// diff inside the window and converges to the target ratio.
TEST(RateLimiterTest, RandomInterleavingStaysWithinTolerance) {
  RateLimiter limiter = MakeLimiter(1.0, 100, 8.0);
  limiter.Insert(100);
  Rng rng(5);
  for (int step = 0; step < 100000; ++step) {
    if (rng.Uniform() < 0.7) {  // the inserter is the faster side
      if (limiter.CanInsert(1)) {
        limiter.Insert(1);
      }
    } else if (limiter.CanSample(1)) {
      limiter.Sample(1);
    }
    ASSERT_GE(limiter.diff(), limiter.min_diff());
    ASSERT_LE(limiter.diff(), limiter.max_diff());
  }
  const double inserts_after_warm_up = static_cast<double>(limiter.inserts()) - 100.0;
  EXPECT_NEAR(static_cast<double>(limiter.samples()), inserts_after_warm_up, 8.0);
  EXPECT_GT(limiter.samples(), 20000u);
}

TEST(RateLimiterTest, DeletesShrinkSizeAndCanReturnToWarmUp) {
  RateLimiter limiter = MakeLimiter(1.0, 3, 1.0);
  limiter.Insert(3);
  EXPECT_TRUE(limiter.CanSample(1));
  limiter.Delete(1);
  EXPECT_EQ(limiter.size(), 2u);
  EXPECT_EQ(limiter.deletes(), 1u);
  EXPECT_FALSE(limiter.CanSample(1));
  EXPECT_TRUE(limiter.CanInsert(100));
}

TEST(RateLimiterTest, ReportsWhichBatchSizesAreDeadlockFree) {
  RateLimiter limiter = MakeLimiter(1.0, 10, 2.0);  // window width 4
  EXPECT_TRUE(limiter.IsDeadlockFree(1, 1));
  EXPECT_TRUE(limiter.IsDeadlockFree(2, 2));
  EXPECT_FALSE(limiter.IsDeadlockFree(4, 2));
  // And the deadlock is real: inserts of 4 and samples of 2 both blocked.
  limiter.Insert(10);  // diff 10, window [8, 12]
  limiter.Sample(1);   // diff 9
  EXPECT_FALSE(limiter.CanInsert(4));
  EXPECT_FALSE(limiter.CanSample(2));
}

}  // namespace
}  // namespace airdrop::replay
