// Pearson's chi-square goodness-of-fit statistic, shared by the replay tests
// that check sampled frequencies against P(i). Test-only helper.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <span>

namespace airdrop::replay::testing {

// Upper 1e-3 quantiles of the chi-square distribution, chi2.ppf(0.999, df):
// a correct sampler fails a test with a fixed seed with probability 1e-3.
inline constexpr double kChiSquare999Df9 = 27.877;
inline constexpr double kChiSquare999Df19 = 43.820;
inline constexpr double kChiSquare999Df49 = 85.351;

// sum_i (observed_i - n p_i)^2 / (n p_i) over the cells with p_i > 0, where n
// is the total count. A count in a cell with p_i == 0 is a test failure.
inline double ChiSquareStatistic(std::span<const std::uint64_t> observed,
                                 std::span<const double> probabilities) {
  EXPECT_EQ(observed.size(), probabilities.size());
  double n = 0.0;
  for (std::uint64_t count : observed) n += static_cast<double>(count);
  double statistic = 0.0;
  for (std::size_t i = 0; i < observed.size(); ++i) {
    if (probabilities[i] == 0.0) {
      EXPECT_EQ(observed[i], 0u) << "cell " << i << " has probability 0";
      continue;
    }
    const double expected = n * probabilities[i];
    const double difference = static_cast<double>(observed[i]) - expected;
    statistic += difference * difference / expected;
  }
  return statistic;
}

}  // namespace airdrop::replay::testing
