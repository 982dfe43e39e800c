#include "common/sim/uav_env.h"

#include <algorithm>
#include <cmath>

#include "common/base/status.h"
#include "common/sim/geometry.h"
#include "common/sim/shaping.h"
#include "common/sim/tasks.h"

namespace airdrop {
namespace {

// The gust stream of an episode is derived from its (seed, episode) stream
// with this id, so it never overlaps the initial-condition stream.
constexpr uint64_t kGustStream = 0x6057ULL;

}  // namespace

double ShapingPotential(const UavState& s, const EnvParams& p) {
  return TaskOf(p.task).Potential(s, LineOfSightOf(s), p);
}

ValueBounds ValueBoundsOf(const EnvParams& p) {
  const Task& task = TaskOf(p.task);
  ValueBounds b;
  constexpr float kMargin = 1e-4f;
  for (const Interval& row : task.ObservationBounds(p)) {
    b.obs_lo.push_back(static_cast<float>(row.lo) - kMargin);
    b.obs_hi.push_back(static_cast<float>(row.hi) + kMargin);
  }
  // Shaping: each factor is in [0, 1] but the pbrs distance term, which is
  // in [1 - longest / guidance_max_range, 1] (the task's longest distance).
  Interval step = task.ShapingBounds(p);
  AddWeighted(-p.w_smoothness, 0, 1, &step);
  double lo = step.lo, hi = step.hi;
  // With action repeat a transition's reward is sum_{i<k} gamma^i r_i, whose
  // shaping part lies within k times a step's (the terminal reward comes once).
  if (p.action_repeat > 1) {
    const double k = static_cast<double>(p.action_repeat);
    lo = k * std::min(lo, 0.0);
    hi = k * std::max(hi, 0.0);
  }
  const double terminal_lo = std::min({0.0, p.win_reward, -p.out_of_bounds_penalty});
  const double terminal_hi = std::max({0.0, p.win_reward, -p.out_of_bounds_penalty});
  const double margin =
      1e-4 * (1.0 + std::max(std::abs(lo), std::abs(hi)) + std::abs(terminal_hi - terminal_lo));
  b.reward_lo = lo + terminal_lo - margin;
  b.reward_hi = hi + terminal_hi + margin;
  return b;
}

VecEnv::VecEnv(const EnvParams& params, int num_envs)
    : params_(params),
      task_(&TaskOf(params.task)),
      obs_dim_(task_->ObservationSize(params)),
      states_(static_cast<size_t>(num_envs)),
      sight_(static_cast<size_t>(num_envs)),
      phi_(static_cast<size_t>(num_envs), 0.0),
      over_(static_cast<size_t>(num_envs), 1) {
  AIRDROP_CHECK(num_envs >= 1);
  // config::Validate refuses a mode the task does not define (drop has no
  // paper shaping, progress is drop's only).
  AIRDROP_CHECK(task_->HasRewardMode(params_.reward_mode == config::REWARD_MODE_UNSPECIFIED
                                         ? config::PAPER
                                         : params_.reward_mode));
  // One gust stream per slot, seeded by each Reset / SetState.
  gust_rngs_.resize(static_cast<size_t>(num_envs));
}

UavState VecEnv::InitialState(const EnvParams& p, uint64_t seed, uint64_t episode_id) {
  const Task& task = TaskOf(p.task);
  Rng rng(seed, episode_id);
  UavState s;
  s.x = rng.Uniform(0.0, p.airspace_m);
  s.z = rng.Uniform(0.0, p.airspace_m);
  s.psi = rng.Uniform(0.0, kTwoPi);
  s.ns = 0.0;
  task.PlaceTarget(p, &rng, &s);
  DrawWind(p, &rng, &s);
  task.DrawAfterWind(p, &rng, &s);
  s.steps = 0;
  return s;
}

void VecEnv::Reset(int i, uint64_t seed, uint64_t episode_id) {
  SetState(i, InitialState(params_, seed, episode_id), DeriveSeed(seed, episode_id));
}

void VecEnv::SetState(int i, const UavState& state, uint64_t gust_seed) {
  const size_t si = static_cast<size_t>(i);
  gust_rngs_[si] = Rng(gust_seed, kGustStream);
  states_[si] = state;
  sight_[si] = LineOfSightOf(state);
  phi_[si] = params_.reward_mode == config::PAPER ? 0.0 : Potential(state, sight_[si]);
  over_[si] = 0;
}

void VecEnv::ObserveOne(int i, float* obs) const {
  const size_t si = static_cast<size_t>(i);
  task_->Observe(states_[si], sight_[si], params_, obs);
}

void VecEnv::Observe(float* obs) const {
  for (int i = 0; i < num_envs(); ++i) ObserveOne(i, obs + static_cast<ptrdiff_t>(i) * obs_dim_);
}

double VecEnv::Potential(const UavState& s, const LineOfSight& los) const {
  // Phi for pbrs, built from the same factors as F (spec §3); turn round and
  // guidance reuse the step's line of sight. Progress: the task's path.
  if (params_.reward_mode == config::PROGRESS) return task_->ProgressPath(s, params_);
  return task_->Potential(s, los, params_);
}

void VecEnv::Step(const float* actions, StepOutput* out) {
  const size_t n = states_.size();
  const size_t dim = static_cast<size_t>(obs_dim_);
  out->next_obs.resize(n * dim);
  out->reward.resize(n);
  out->terminal.resize(n);
  out->done.resize(n);
  out->outcome.resize(n);
  const double step_length = params_.speed * params_.step_s;
  for (size_t i = 0; i < n; ++i) {
    if (over_[i]) {  // finished and not reset: left as it is
      out->reward[i] = 0.0f;
      out->terminal[i] = 0;
      out->done[i] = 1;
      out->outcome[i] = Outcome::kNone;
      continue;
    }
    UavState& s = states_[i];
    double a = actions[i];
    if (std::isnan(a)) {
      a = 0.0;
      ++nan_actions_;
    }
    a = std::clamp(a, -1.0, 1.0);
    const LineOfSight before = sight_[i];
    const double phi_before = phi_[i];

    const UavState next = [&] {
      UavState t = Propagate(s, a * params_.ny_max, params_);
      t.steps = s.steps + 1;
      // The state holds the wind of the step it starts.
      if (params_.wind_gusts) AdvanceGusts(params_, &gust_rngs_[i], &t);
      return t;
    }();
    const LineOfSight after = LineOfSightOf(next);

    Outcome outcome = Outcome::kNone;
    const double size = params_.airspace_m;
    if (next.x < 0.0 || next.x > size || next.z < 0.0 || next.z > size) {
      outcome = Outcome::kOutOfBounds;
    } else if (task_->IsWin(next, after, params_)) {
      outcome = Outcome::kWin;
    } else if (next.steps >= params_.max_steps) {
      outcome = Outcome::kTimeout;
    }
    const bool terminal = outcome == Outcome::kWin || outcome == Outcome::kOutOfBounds;

    double shaping;
    if (params_.reward_mode == config::PBRS) {
      // Phi of the absorbing terminal state is 0 (Ng et al. 1999).
      const double phi_after = terminal ? 0.0 : Potential(next, after);
      shaping = params_.gamma * phi_after - phi_before;
      phi_[i] = phi_after;
    } else if (params_.reward_mode == config::PROGRESS) {
      // The path after the step, also where the episode ends: a win leaves
      // little of it, leaving the airspace the rest unflown.
      const double path_after = task_->ProgressPath(next, params_);
      shaping = params_.w_distance * (phi_before - path_after) / step_length;
      phi_[i] = path_after;
    } else {
      // The paper's shaping (spec §3): the manoeuvre factor and the task's
      // own (turn round Eq. 15, F = w_h h + w_m m; guidance Eq. 16,
      // F = w_d q + w_m m).
      shaping = params_.w_manoeuvre * ManoeuvreFactor(a, before.heading_error) +
                task_->PaperTerm(before, after, step_length, params_);
    }
    // Optional control-effort term (not in the paper): |change of a| / 2.
    const double smoothness_cost = params_.w_smoothness * std::abs(a - s.ns / params_.ny_max) * 0.5;
    const double terminal_reward = outcome == Outcome::kWin ? params_.win_reward
                                   : outcome == Outcome::kOutOfBounds
                                       ? -params_.out_of_bounds_penalty
                                       : 0.0;
    const double reward = shaping - smoothness_cost + terminal_reward;

    s = next;
    sight_[i] = after;
    task_->Observe(next, after, params_, out->next_obs.data() + i * dim);
    out->reward[i] = static_cast<float>(reward);
    out->terminal[i] = terminal ? 1 : 0;
    out->done[i] = outcome != Outcome::kNone ? 1 : 0;
    out->outcome[i] = outcome;
    over_[i] = out->done[i];
  }
}

}  // namespace airdrop
