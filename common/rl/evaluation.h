// Monte-Carlo evaluation (spec §5): run a deterministic policy for N episodes
// on evaluation seeds, count wins and report a 95 % Wilson interval (and,
// with wind, the win rate by wind-speed band, spec §6).
// Episode i always starts from VecEnv::InitialState(params, seed, i), so two
// policies evaluated with the same seed fly the same episodes.
// Thread-safety: free functions; the policy object is used by one thread.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/nn/mlp.h"
#include "common/sim/uav_env.h"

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

// The episodes of one wind-speed band (spec §6): mean wind speed in
// [lo_mps, hi_mps), the last band closed at env.wind_max_mps.
struct WindBand {
  double lo_mps = 0, hi_mps = 0;
  int64_t episodes = 0;
  int64_t wins = 0;
  double win_rate = 0;
  double mean_steps_to_win = 0;
};

// The width of Evaluate()'s wind bands (spec §6: 0-5, 5-10, 10-15 m/s).
inline constexpr double kWindBandMps = 5.0;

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
  // With wind (env.wind_max_mps > 0): wins by the episode's mean wind
  // speed, in bands of kWindBandMps from 0 to wind_max_mps; empty without.
  std::vector<WindBand> wind_bands;
  std::vector<EpisodeTrace> traces;  // the first `trace_episodes` episodes
  std::string ToJson() const;        // without traces; wind_bands only if any
};

struct EvalOptions {
  int episodes = 1000;
  uint64_t seed = 990000;
  int vector_width = 256;  // environments stepped together
  int trace_episodes = 0;  // keep full traces of this many episodes
};

// With params.action_repeat = k the policy decides every k steps of an
// episode and its action is held in between (agent.action_repeat).
EvalResult Evaluate(const EnvParams& params, const EvalOptions& options, const BatchPolicy& policy);

// The actor network as a BatchPolicy (uses `actor`'s buffers).
BatchPolicy MlpPolicy(Mlp* actor);
}  // namespace airdrop
