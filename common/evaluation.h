// Monte-Carlo evaluation (SPEC 5): run a deterministic policy for N episodes
// on evaluation seeds, count wins and report a 95 % Wilson interval.
// Episode i always starts from VecEnv::InitialState(params, seed, i), so two
// policies evaluated with the same seed fly the same episodes.
// Thread-safety: free functions; the policy object is used by one thread.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/mlp.h"
#include "common/uav_env.h"

namespace airdrop {

// Maps a batch of observations (obs_dim x n, column per env) to n actions.
using BatchPolicy = std::function<void(const ConstMatrixMap& obs, float* actions)>;

struct WilsonInterval {
  double lo = 0, hi = 0;
};
WilsonInterval Wilson95(int64_t wins, int64_t trials);

struct EpisodeTrace {
  uint64_t episode = 0;
  Outcome outcome = Outcome::kNone;
  std::vector<UavState> states;  // initial state then one per step
  std::vector<float> actions;
  std::vector<float> rewards;
};

struct EvalResult {
  int64_t episodes = 0;
  int64_t wins = 0;
  int64_t out_of_bounds = 0;
  int64_t timeouts = 0;
  double win_rate = 0;
  WilsonInterval ci95;
  double mean_steps_to_win = 0;
  double mean_reward = 0;
  // Mean |a_t - a_{t-1}| over all steps: 0 for a smooth policy, up to 2 for
  // bang-bang chattering.
  double mean_abs_action_change = 0;
  std::vector<EpisodeTrace> traces;  // the first `trace_episodes` episodes
  std::string ToJson() const;        // without traces
};

struct EvalOptions {
  int episodes = 1000;
  uint64_t seed = 990000;
  int vector_width = 256;  // environments stepped together
  int trace_episodes = 0;  // keep full traces of this many episodes
};

EvalResult Evaluate(const EnvParams& params, const EvalOptions& options, const BatchPolicy& policy);

// The actor network as a BatchPolicy (uses `actor`'s buffers).
BatchPolicy MlpPolicy(Mlp* actor);
// SPEC 5 reference controller: N_s = clip(delta_psi * v / (g T)).
BatchPolicy ProportionalPolicy(const EnvParams& params);

}  // namespace airdrop
