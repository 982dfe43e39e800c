// One validator per section of the run configuration (the messages of
// common/proto/config.proto). Each is the single source of its section's
// limits: config::Validate() (config.h) runs them all on a resolved
// RunConfig, and the components built from a section call the same function
// on it (replay::MakeReplayTable calls ValidateReplay, DdpgOptions::FromConfig
// ValidateAgent), so a value the configuration accepts is one they accept.
//
// Every validator reports all problems of its section in one Status, joined
// by "; ", each naming the field by its path from RunConfig and the value:
//   replay.alpha must be in [0, 1] (got 1.5)
//   agent.actor_lr must be finite (got nan)
// A non-finite double is reported once, as not finite, and skipped by the
// range checks. The sections must be resolved (config::ResolveDefaults()):
// an unset field reads as its schema default, and an unset task default as 0.
//
// Free functions without shared state: safe to call concurrently.
#pragma once

#include "common/base/status.h"
#include "common/proto/config.pb.h"

namespace airdrop::config {

// spec §1-2: physical quantities positive, ranges consistent and samplable
// in the airspace, max_steps >= 1. spec §6: the wind speed range in [0, v)
// with min <= max, the strongest wind (with gusts: max + sqrt(2) x the gust
// clip) below the airspeed v, gust kappa in (0, 1], sigma and clip >= 0,
// the run-in tolerance in (0, 180] degrees.
Status ValidateEnv(const EnvConfig& env);

// spec §3: a mode set, weights and terminal rewards in [0, 1000], the drop
// run-in leg in [0, 1e6] m, progress's one weight w_d. What each task
// accepts of it (its modes; with reward.mode=paper only the weights of its
// own factors, turn round Eq. 15, F = w_h h + w_m m, guidance Eq. 16,
// F = w_d q + w_m m) its Task checks (common/sim/task.h, Task::Validate),
// which Validate() (config.h) runs after the sections.
Status ValidateReward(const RewardConfig& reward);

// spec §4 networks and optimiser: learning rates in (0, 1], gamma in [0, 1],
// tau in (0, 1], Adam's betas in [0, 1), hidden layers of 1-4096 units, TD3
// options in range; every value the learner keeps as a float representable
// as one. `state_dim` (the task's observation size, common/sim/tasks.h
// ObservationSize) sizes the actor, which must fit the learner's weights
// message (config_limits.h).
Status ValidateAgent(const AgentConfig& agent, int state_dim);

// spec §4 OU noise (Eq. 34): kappa >= 0, sigma >= 0, dt > 0, and
// kappa * dt < 2, beyond which the discrete update x += kappa (mu - x) dt
// overshoots more every step and diverges.
Status ValidateNoise(const NoiseConfig& noise);

// spec §4 replay: alpha in [0, 1], beta0 in [0, 1], eps > 0, sizes
// consistent (1 <= batch_size <= capacity, min_size in [batch_size,
// capacity], wire bounds), and a rate-limiter tolerance of at least
// max(1, batch_size / learn_every) samples, the least the limiter accepts.
Status ValidateReplay(const ReplayConfig& replay);

// Episode budget, logging, validation (keep_best_policy needs it) and
// checkpoint triggers.
Status ValidateSchedule(const ScheduleConfig& schedule);

// spec §5: at least one test episode.
Status ValidateEval(const EvalConfig& eval);

}  // namespace airdrop::config
