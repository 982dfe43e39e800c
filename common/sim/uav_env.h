// The UAV airdrop environment of spec §1-3 and 6: the point-mass
// model of common/sim/dynamics.h under one task (common/sim/task.h: turn
// round, guidance or drop), which says what is observed, where the target
// is, when an episode is won and how it is shaped (modes `paper`, `pbrs`,
// `progress`, as the task defines them).
//
// VecEnv steps many independent episodes at once, struct-of-arrays, so one
// call amortises the per-step work. Each episode's initial condition, and
// its gusts, are drawn from its own random streams (seed, episode id), so an
// episode can be replayed bit-for-bit regardless of how many environments
// run beside it.
//
// Thread-safety: a VecEnv is a value type; distinct objects may be used from
// distinct threads, one object must not be used concurrently. The free
// functions are pure.
#pragma once

#include <cstdint>
#include <vector>

#include "common/base/random.h"
#include "common/sim/dynamics.h"
#include "common/sim/task.h"

namespace airdrop {

// The pbrs potential Phi(s) of p.task (spec §3, README), 0 taken for a
// terminal state by the caller: TargetPotential for turn round and guidance
// (common/sim/shaping.h), DropShapingPotential for drop
// (common/sim/tasks/drop.h).
double ShapingPotential(const UavState& s, const EnvParams& p);

// Everything the model can produce, with a small margin for float rounding:
// per observation component [lo, hi], and the reward range implied by the
// reward configuration (mode, weights, terminal rewards). The replay and the
// learner reject transitions and episodes outside them; actions are always
// in [-1, 1].
struct ValueBounds {
  std::vector<float> obs_lo, obs_hi;
  double reward_lo = 0,
         reward_hi = 0;  // one transition's (k steps with action repeat), terminal included
};
ValueBounds ValueBoundsOf(const EnvParams& p);

// Per-step results written by VecEnv::Step for every environment.
struct StepOutput {
  std::vector<float> next_obs;    // num_envs x obs_dim, row-major (terminal obs on the last step)
  std::vector<float> reward;      // shaped reward of this step
  std::vector<uint8_t> terminal;  // 1 on win or leaving the airspace: no bootstrap
  std::vector<uint8_t> done;      // terminal or time-out: the episode is over
  std::vector<Outcome> outcome;
};

class VecEnv {
 public:
  // `params` must name a reward mode its task defines (an unset one steps
  // as paper).
  VecEnv(const EnvParams& params, int num_envs);

  int num_envs() const { return static_cast<int>(states_.size()); }
  int obs_dim() const { return obs_dim_; }
  const EnvParams& params() const { return params_; }
  const Task& task() const { return *task_; }

  // Starts a new episode in slot i from the random stream (seed, episode_id);
  // its gusts come from a stream derived from the same pair.
  void Reset(int i, uint64_t seed, uint64_t episode_id);
  // Starts slot i from a given state (tests, replays); with gusts, they are
  // drawn from the stream `gust_seed` names.
  void SetState(int i, const UavState& state, uint64_t gust_seed = 0);
  const UavState& state(int i) const { return states_[static_cast<size_t>(i)]; }
  bool over(int i) const { return over_[static_cast<size_t>(i)] != 0; }

  // Writes the observation of every slot (num_envs x obs_dim, row-major),
  // the task's (Task::Observe; each task's header gives its rows).
  void Observe(float* obs) const;
  void ObserveOne(int i, float* obs) const;

  // Advances every slot by one decision step with actions in [-1, 1] (clipped;
  // a NaN action is treated as 0 and counted in nan_actions()). Slots whose
  // episode is over and that were not Reset are skipped (done = 1, outcome
  // kNone, reward 0).
  void Step(const float* actions, StepOutput* out);

  uint64_t nan_actions() const { return nan_actions_; }

  // The initial condition of an episode, as Reset would draw it: position
  // and heading uniform; the target as its task says (Task::PlaceTarget);
  // then, only if wind_max_mps > 0, the wind's speed and direction
  // (DrawWind); then the task's extras (Task::DrawAfterWind; drop's psi_run
  // uniform in [0, 2pi)). The draws after the target leave it where it is
  // without them, so the episode with wind starts where the same episode
  // without wind does, and drop's episodes start where guidance's do.
  static UavState InitialState(const EnvParams& p, uint64_t seed, uint64_t episode_id);

 private:
  // Phi(s) for pbrs, the path still to fly for progress.
  double Potential(const UavState& s, const LineOfSight& los) const;

  EnvParams params_;
  const Task* task_;
  int obs_dim_ = 0;
  std::vector<UavState> states_;
  std::vector<Rng> gust_rngs_;  // one stream per slot, reseeded per episode
  // Line of sight and potential of each slot's current state, kept so that
  // each step computes them once (they are the next step's "before" values;
  // drop's planner potential is costly).
  std::vector<LineOfSight> sight_;
  std::vector<double> phi_;
  std::vector<uint8_t> over_;
  uint64_t nan_actions_ = 0;
};

}  // namespace airdrop
