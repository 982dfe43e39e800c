// One task of the environment (spec §2: turn round and guidance; spec §6:
// drop): everything about an episode that is not the point-mass model of
// common/sim/dynamics.h. A task says what the policy observes, where the
// target is drawn, when an episode is won, how it is shaped in each reward
// mode and what bounds that puts on the rewards, and which configuration it
// resolves to and accepts. VecEnv (common/sim/uav_env.h) steps the dynamics
// under one Task; the policy runtime (common/policy/policy.h) observes
// through the same one; the configuration pipeline fills and checks a run's
// configuration through it. TaskOf (common/sim/tasks.h) names each.
//
// A new task is a class derived from Task in its own file under tasks/ and
// one entry in the registry (common/sim/tasks.cc).
//
// Thread-safety: a Task is immutable and holds no state; the one object of
// each task is shared by every thread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/base/random.h"
#include "common/proto/config.pb.h"
#include "common/sim/dynamics.h"
#include "common/sim/shaping.h"

namespace airdrop {

// A task's column of the task-dependent defaults: the fields config.proto
// leaves without a [default].
struct TaskDefaults {
  int32_t max_steps = 0;
  double wind_min_mps = 0;
  double wind_max_mps = 0;
  int32_t episodes = 0;
  int32_t learn_every = 0;
  int32_t batch_size = 0;
  int32_t capacity = 0;
  std::vector<int32_t> actor_hidden;
  std::vector<int32_t> critic_hidden;
  config::RewardMode reward_mode = config::REWARD_MODE_UNSPECIFIED;
  double w_heading = 0;
  double w_distance = 0;
  double w_manoeuvre = 0;
  int32_t validate_every = 0;
  bool twin_critics = false;
  int32_t action_repeat = 1;
  bool observe_planner = false;
};

// Which factors a task's paper shaping (reward.mode=paper, spec §3) adds
// beside the manoeuvre factor m: turn round the heading factor h (Eq. 15),
// guidance the distance factor q (Eq. 16); a task without a paper mode
// neither.
struct PaperFactors {
  bool heading = false;
  bool distance = false;
};

class Task {
 public:
  virtual ~Task() = default;

  virtual config::Task id() const = 0;
  // As configurations spell it ("turn_round", config::TaskName).
  virtual const char* name() const = 0;

  // The observation: the task's rows, then with observe_edges three edge
  // rays, min(1, distance to the airspace's edge / edge_ray_range_m) along
  // the heading and 45 degrees left and right of it. Everything that
  // observes (the environment, the policy runtime) writes it here.
  int ObservationSize(const EnvParams& p) const;
  // Writes ObservationSize(p) floats for state `s`, whose line of sight is
  // `los` (LineOfSightOf(s)).
  void Observe(const UavState& s, const LineOfSight& los, const EnvParams& p,
               float* observation) const;
  // Per row, the range Observe can write for any state the model produces.
  std::vector<Interval> ObservationBounds(const EnvParams& p) const;
  // The row holding delta_psi / pi (the proportional controller's input).
  virtual int HeadingErrorRow() const = 0;

  // The start of an episode (VecEnv::InitialState): after the UAV's
  // position and heading, PlaceTarget draws the target from `rng`; after
  // the wind (DrawWind), DrawAfterWind draws whatever else the task has.
  virtual void PlaceTarget(const EnvParams& p, Rng* rng, UavState* s) const = 0;
  virtual void DrawAfterWind(const EnvParams& p, Rng* rng, UavState* s) const;

  // Whether state `s` (inside the airspace), with line of sight `los`,
  // wins the episode.
  virtual bool IsWin(const UavState& s, const LineOfSight& los, const EnvParams& p) const = 0;

  // Shaping (spec §3). The reward modes the task defines (an unset mode
  // steps as paper).
  virtual bool HasRewardMode(config::RewardMode mode) const = 0;
  // pbrs: the potential Phi(s) of a state that is not terminal (that of a
  // terminal one is 0).
  virtual double Potential(const UavState& s, const LineOfSight& los, const EnvParams& p) const = 0;
  // paper: F = w_m m(a, delta_psi before the step) + this task's own term,
  // from the lines of sight before and after the step. Only for a task that
  // has the mode.
  virtual double PaperTerm(const LineOfSight& before, const LineOfSight& after, double step_length,
                           const EnvParams& p) const;
  // progress: the path P(s) still to fly, in metres; a step is rewarded
  // w_d (P(s) - P(s')) / (v T). Only for a task that has the mode.
  virtual double ProgressPath(const UavState& s, const EnvParams& p) const;
  // The range of one step's shaping term in p.reward_mode, before the
  // smoothness cost and the terminal rewards.
  virtual Interval ShapingBounds(const EnvParams& p) const = 0;

  // Configuration: the task's defaults and its paper shaping's factors.
  virtual TaskDefaults Defaults() const = 0;
  virtual PaperFactors PaperShapingFactors() const = 0;
  // Fills the unset task-dependent fields of `cfg` with Defaults(), with 0
  // for a reward weight the task's paper shaping does not use when
  // reward.mode is paper and for w_heading / w_manoeuvre with
  // reward.mode=progress. Set fields are never changed.
  void ApplyDefaults(config::RunConfig* cfg) const;
  // Appends to `problems` what the task refuses in a resolved `cfg`,
  // beyond the limits of each section (common/config/config_validate.h).
  virtual void Validate(const config::RunConfig& cfg, std::vector<std::string>* problems) const = 0;

 protected:
  // The task's own rows of the observation.
  virtual int RowCount(const EnvParams& p) const = 0;
  virtual void WriteRows(const UavState& s, const LineOfSight& los, const EnvParams& p,
                         float* rows) const = 0;
  virtual void AddRowBounds(const EnvParams& p, std::vector<Interval>* rows) const = 0;
};

// For PlaceTarget: the target uniform over the airspace at a range in
// [min_range_m, max_range_m] of the UAV, by rejection sampling (uniform over
// the admissible region).
void PlaceTargetAtRange(const EnvParams& p, double min_range_m, double max_range_m, Rng* rng,
                        UavState* s);

}  // namespace airdrop
