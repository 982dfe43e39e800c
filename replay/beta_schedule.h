// Annealing of the importance-sampling exponent beta (paper Eq. 31; the spec
// section 4: beta starts at beta0 = 0.4 and grows by 1e-4 per learner update,
// capped at 1). A pure function; thread-safe.
#pragma once

#include <algorithm>
#include <cstdint>

namespace airdrop::replay {

// beta after `num_updates` learner updates: min(1, beta0 + increment * num_updates).
constexpr double BetaAt(double beta0, double increment, std::uint64_t num_updates) {
  return std::min(1.0, beta0 + increment * static_cast<double>(num_updates));
}

}  // namespace airdrop::replay
