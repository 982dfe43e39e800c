// ReplayTableOptions: the shape of a replay table (replay/replay_table.h),
// which its snapshots (replay/table_snapshot.h) carry too.
// A plain value type.
#pragma once

#include <cstddef>

namespace airdrop::replay {

struct ReplayTableOptions {
  std::size_t capacity = 0;    // D: items kept, >= 1 (5000 turn round, 10000 guidance)
  std::size_t state_dim = 0;   // dim(S), >= 1
  std::size_t action_dim = 1;  // dim(A), >= 1
  double alpha = 0.5;          // priority exponent, in [0, 1]; 0 = uniform (UER)
  double priority_eps = 1e-4;  // eps of Eq. 28, finite and > 0
};

}  // namespace airdrop::replay
