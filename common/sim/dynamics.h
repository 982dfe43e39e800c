// The UAV model of spec §1 and 6: a constant-speed 3-DoF point mass in a
// square airspace, integrated exactly over each step (a circular arc for
// constant overload) relative to an air mass that may move (the episode's
// mean wind plus optional OU gusts). Also the parameters of a run's
// environment (EnvParams) and the state of one UAV and its target.
//
// The dynamics know nothing of the tasks: what a task observes, how its
// episodes start, end and are rewarded is its Task (common/sim/task.h).
//
// Thread-safety: value types and pure functions (the random draws use the
// caller's Rng).
#pragma once

#include <algorithm>
#include <cstdint>

#include "common/base/random.h"
#include "common/proto/config.pb.h"

namespace airdrop {

// Everything the environment needs, in SI units, taken from a resolved
// RunConfig: the model's parameters, and the task's rules' (task, ranges,
// reward, observation options), which the dynamics do not read.
// The configuration is the one source of its values: a default-constructed
// EnvParams holds those of config::DefaultConfig(config::TURN_ROUND) (spec §1-3
// and the turn-round task defaults), so tests and benchmarks that start from
// EnvParams{} and change a few fields model what a run would. (That
// constructor is defined beside the task registry, common/sim/tasks.cc,
// which holds the turn-round task's defaults.)
struct EnvParams {
  EnvParams();
  static EnvParams FromConfig(const config::RunConfig& cfg);
  // The environment a policy is tested and validated in: FromConfig(cfg)
  // with action_repeat = eval.action_repeat (0: agent.action_repeat).
  static EnvParams ForEvaluation(const config::RunConfig& cfg);

  config::Task task{};
  double airspace_m = 0;
  double speed = 0;
  double ny_max = 0;
  double gravity = 0;
  double step_s = 0;
  double win_heading_rad = 0;
  double turn_round_min_target_m = 0;
  double drop_radius_m = 0;
  double guidance_min_range_m = 0;
  double guidance_max_range_m = 0;
  int max_steps = 0;
  // Wind (spec §6): mean speed per episode uniform in [wind_min_mps,
  // wind_max_mps] (no draw at all when wind_max_mps is 0), direction uniform;
  // optional OU gusts per component, clipped to +-gust_max_mps.
  double wind_min_mps = 0;
  double wind_max_mps = 0;
  bool wind_gusts = false;
  double gust_kappa = 0;
  double gust_sigma_mps = 0;
  double gust_max_mps = 0;
  // Drop: the ground track must be within this of psi_run to win.
  double run_in_tolerance_rad = 0;
  // Reward (spec §3). In `paper` mode each task adds its own factors
  // only: turn round w_heading and w_manoeuvre (Eq. 15), guidance w_distance
  // and w_manoeuvre (Eq. 16); `pbrs` builds Phi from all three (drop: towards
  // its aim point, DropAimPoint, which goes at most run_in_leg_m behind the
  // drop position).
  config::RewardMode reward_mode{};
  double win_reward = 0;
  double w_heading = 0;
  double w_distance = 0;
  double w_manoeuvre = 0;
  double w_smoothness = 0;
  double out_of_bounds_penalty = 0;
  double run_in_leg_m = 0;
  bool planner_path = false;  // drop, pbrs: the planner's path in the distance term
  bool observe_edges = false;
  bool observe_planner = false;  // drop: the planner's command as a row
  double edge_ray_range_m = 0;
  double gamma = 0;  // needed by pbrs
  // agent.action_repeat: the policy decides every action_repeat steps
  // (common/rl/rollout.h, Evaluate); a transition's reward sums that many steps.
  int action_repeat = 1;

 private:
  explicit EnvParams(const config::RunConfig& cfg);
};

// The physical state of one UAV and its target.
struct UavState {
  double x = 0, z = 0;  // m, x North, z East
  double psi = 0;       // azimuth of the air heading, [0, 2pi)
  double ns = 0;        // overload applied in the last step, g
  double target_x = 0, target_z = 0;
  // The wind (m/s; the air mass moves towards +x North, +z East) that the
  // next step applies: the episode's mean wind plus the gust components
  // (0 without gusts). Zero wind (the default, and the guidance and
  // turn-round tasks unless configured) leaves every step exactly as
  // without it.
  double wind_x = 0, wind_z = 0;
  double wind_mean_x = 0, wind_mean_z = 0;
  double gust_x = 0, gust_z = 0;
  // Drop (spec §6): the required run-in heading, [0, 2pi).
  double psi_run = 0;
  int steps = 0;
};

// Why an episode ended (kNone while running).
enum class Outcome : uint8_t { kNone = 0, kWin = 1, kOutOfBounds = 2, kTimeout = 3 };

// Exact integration of one step at constant overload (spec §1): the UAV moves
// along a circular arc (a straight line when ns == 0) relative to the air,
// and drifts with the wind by (wind_x, wind_z) * T (spec §6; psi is the air
// heading). Positive ns turns clockwise. Returns the new state (steps and
// the wind are not touched).
UavState Propagate(const UavState& s, double ns, const EnvParams& p);

// Heading error delta_psi = wrap(psi_LOS - psi) in (-pi, pi] and LOS range.
double HeadingError(const UavState& s);
double RangeToTarget(const UavState& s);

// Both, as a step computes them once for its observation, win test and
// shaping.
struct LineOfSight {
  double heading_error = 0;  // HeadingError
  double range = 0;          // RangeToTarget, m
};
inline LineOfSight LineOfSightOf(const UavState& s) { return {HeadingError(s), RangeToTarget(s)}; }

// The azimuth chi of the ground velocity (v cos psi + wind_x, v sin psi +
// wind_z), [0, 2pi); psi itself without wind. Defined everywhere because the
// configuration keeps the wind below the airspeed.
double GroundTrack(const UavState& s, const EnvParams& p);
// The same for air heading `psi` in the wind (wind_x, wind_z) at airspeed
// `speed` (the planner's form: common/sim/drop_planner.h).
double GroundTrack(double psi, double wind_x, double wind_z, double speed);

// The largest wind speed the model can produce: wind_max_mps, plus
// sqrt(2) x the per-component gust clip with gusts.
double WindSpeedBound(const EnvParams& p);
// The farthest the UAV can be from a target inside the airspace: the
// diagonal, plus the one step (at most (v + |W|) T) with which it leaves.
double MaxRange(const EnvParams& p);
// The tightest turn: radius v^2 / (g Ny_max), 1.36 km by default (spec §6).
double MinTurnRadius(const EnvParams& p);

// agent.action_repeat: the policy decides at an episode's steps 0, k, 2k, ...
// and holds its action in between (training, common/rl/rollout.h, and
// evaluation use this one rule).
inline bool IsDecisionStep(const UavState& s, const EnvParams& p) {
  return s.steps % std::max(1, p.action_repeat) == 0;
}

// The episode's mean wind (spec §6), drawn from `rng` only when wind_max_mps
// > 0: speed uniform in [wind_min_mps, wind_max_mps], direction uniform;
// the gusts start at 0.
void DrawWind(const EnvParams& p, Rng* rng, UavState* s);
// One OU step of the gusts of `s` (wind_gusts), from `rng`; sets the wind
// the next step applies.
void AdvanceGusts(const EnvParams& p, Rng* rng, UavState* s);

}  // namespace airdrop
