// Ornstein-Uhlenbeck exploration noise (Eq. 34), one independent process per
// environment: x <- x + kappa (mu - x) dt + sigma sqrt(dt) N(0, 1).
// Value type; not thread-safe.
#pragma once

#include <cmath>
#include <vector>

#include "common/base/random.h"

namespace airdrop {

struct OuOptions {
  double kappa = 0.15;
  double mu = 0.0;
  double sigma = 0.2;
  double dt = 1.0;
};

class OuNoise {
 public:
  OuNoise(const OuOptions& options, int num_processes, uint64_t seed)
      : options_(options), state_(static_cast<size_t>(num_processes), options.mu), rng_(seed) {}

  // Advances process i one step and returns its new value.
  double Sample(int i) {
    double& x = state_[static_cast<size_t>(i)];
    x += options_.kappa * (options_.mu - x) * options_.dt +
         options_.sigma * std::sqrt(options_.dt) * rng_.Normal();
    return x;
  }
  // Restarts process i at its mean (at the start of an episode).
  void Reset(int i) { state_[static_cast<size_t>(i)] = options_.mu; }
  // Scales sigma, e.g. for per-actor exploration levels (Ape-X).
  void set_sigma(double sigma) { options_.sigma = sigma; }
  const OuOptions& options() const { return options_; }
  int size() const { return static_cast<int>(state_.size()); }

 private:
  OuOptions options_;
  std::vector<double> state_;
  Rng rng_;
};

}  // namespace airdrop
