// The UAV airdrop environment of SPEC sections 1-3 and 6: a constant-speed
// 3-DoF point mass in a square airspace, integrated exactly over each
// decision step (a circular arc for constant overload) relative to an air
// mass that may move (wind, optional gusts), with the two tasks of the paper
// (turn round, guidance) and SPEC 6's drop (guidance with wind and a run-in
// heading to meet), their observations, win/loss rules and shaped rewards
// (modes `paper` and `pbrs`; drop has `pbrs` only).
//
// VecEnv steps many independent episodes at once, struct-of-arrays, so one
// call amortises the per-step work. Each episode's initial condition, and
// its gusts, are drawn from its own random streams (seed, episode id), so an
// episode can be replayed bit-for-bit regardless of how many environments
// run beside it.
//
// Thread-safety: a VecEnv is a value type; distinct objects may be used from
// distinct threads, one object must not be used concurrently.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "common/base/random.h"
#include "common/proto/config.pb.h"

namespace airdrop {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;

// Wraps an angle into [0, 2pi).
double WrapTwoPi(double angle);
// Wraps an angle into (-pi, pi].
double WrapPi(double angle);
// Azimuth (from North = +x, clockwise towards East = +z) of the vector (dx, dz).
double Azimuth(double dx, double dz);

// Everything the model needs, in SI units, taken from a resolved RunConfig.
// The configuration is the one source of its values: a default-constructed
// EnvParams holds those of config::DefaultConfig(config::TURN_ROUND) (SPEC 1-3
// and the turn-round task defaults), so tests and benchmarks that start from
// EnvParams{} and change a few fields model what a run would.
struct EnvParams {
  EnvParams();
  static EnvParams FromConfig(const config::RunConfig& cfg);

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
  // Wind (SPEC 6): mean speed per episode uniform in [wind_min_mps,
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
  // Reward (SPEC section 3). In `paper` mode each task adds its own factors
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

  int obs_dim() const;
  // The environment a policy is tested and validated in: FromConfig(cfg)
  // with action_repeat = eval.action_repeat (0: agent.action_repeat).
  static EnvParams ForEvaluation(const config::RunConfig& cfg);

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
  // Drop (SPEC 6): the required run-in heading, [0, 2pi).
  double psi_run = 0;
  int steps = 0;
};

// Why an episode ended (kNone while running).
enum class Outcome : uint8_t { kNone = 0, kWin = 1, kOutOfBounds = 2, kTimeout = 3 };

// Exact integration of one step at constant overload (SPEC 1): the UAV moves
// along a circular arc (a straight line when ns == 0) relative to the air,
// and drifts with the wind by (wind_x, wind_z) * T (SPEC 6; psi is the air
// heading). Positive ns turns clockwise. Returns the new state (steps and
// the wind are not touched).
UavState Propagate(const UavState& s, double ns, const EnvParams& p);

// Distance from (x, z) along azimuth `psi` to the airspace boundary (0 if outside).
double RayToBoundary(double x, double z, double psi, double size);

// Heading error delta_psi = wrap(psi_LOS - psi) in (-pi, pi] and LOS range.
double HeadingError(const UavState& s);
double RangeToTarget(const UavState& s);

// The azimuth chi of the ground velocity (v cos psi + wind_x, v sin psi +
// wind_z), [0, 2pi); psi itself without wind. Defined everywhere because the
// configuration keeps the wind below the airspeed.
double GroundTrack(const UavState& s, const EnvParams& p);
// The same for air heading `psi` in the wind (wind_x, wind_z) at airspeed
// `speed` (the planner's form: common/sim/drop_planner.h).
double GroundTrack(double psi, double wind_x, double wind_z, double speed);
// SPEC 6's win rule of drop: d_LOS <= drop_radius_m and
// |wrap(chi - psi_run)| <= run_in_tolerance_rad. Baselines and evaluation
// use this one definition.
bool IsDropWin(const UavState& s, const EnvParams& p);
// agent.action_repeat: the policy decides at an episode's steps 0, k, 2k, ...
// and holds its action in between (training, common/rl/rollout.h, and
// evaluation use this one rule).
inline bool IsDecisionStep(const UavState& s, const EnvParams& p) {
  return s.steps % std::max(1, p.action_repeat) == 0;
}
// The largest wind speed the model can produce: wind_max_mps, plus
// sqrt(2) x the per-component gust clip with gusts.
double WindSpeedBound(const EnvParams& p);

// The point the drop task's pbrs shaping steers the ground track at, and
// the length of the path it suggests: straight to the aim point, then along
// the run-in line to the drop position. A geometric heuristic for the
// shortest way to arrive aligned (not a planner): pbrs leaves the optimal
// policy as it is whatever the potential, and a potential close to the
// optimal value makes the learner's residual small.
//
// The aim point lies on the run-in line, `back` metres behind the drop
// position (against psi_run), with
//   back = clamp(max(b - R, 3 |e|, -3 b), 0, run_in_leg_m),
// b how far the UAV is behind the drop position along psi_run (negative
// once past it), e its distance from the run-in line and R the minimum turn
// radius v^2 / (g Ny_max) (1.36 km):
//   - b - R: on the line the aim point runs one turn radius ahead of the
//     UAV's projection, line-of-sight path following whose look-ahead lets
//     the available turn rate join the line without overshoot;
//   - 3 |e|: off the line it is never closer to the drop position than
//     three times the offset, so the UAV joins the line well before the
//     drop position instead of cutting in at a steep angle (a pass across
//     the line near the drop position cannot win);
//   - -3 b: past the drop position it moves behind it, so the shaping asks
//     for another run-in rather than for the drop position against psi_run;
//   - run_in_leg_m: far away it is the entry of the run-in leg (8 km, about
//     six turn radii: room to turn onto the line and settle on it).
// Steering the ground track straight at this aim point (a controller that
// sees the state) wins about 92 % of drop's episodes; README, "The drop
// task".
// Every term is continuous in the UAV's position, so the aim point moves
// continuously and meets the UAV only at the drop position. It steers
// starts behind the drop position straight; starts ahead of it are sent
// round with detours the learner has to improve on.
struct DropAim {
  double x = 0, z = 0;  // the aim point
  double path_m = 0;    // |UAV - aim point| + back, in [0, diagonal + 2 run_in_leg_m]
};
DropAim DropAimPoint(const UavState& s, const EnvParams& p);

// The pbrs potential Phi(s) of the task (SPEC 3, README), 0 taken for a
// terminal state by the caller. Turn round and guidance:
//   w_h h(delta_psi) + w_m m(N_s / Ny_max, delta_psi) + w_d (1 - d_LOS / D_max).
// Drop: the same three factors for the aim point of DropAimPoint, with the
// ground track in place of the heading (the track is what the win tests):
//   w_h h(delta_aim) + w_m m(N_s / Ny_max, delta_aim) + w_d (1 - path_m / D_max),
//   delta_aim = wrap(azimuth(aim point - UAV) - chi).
double ShapingPotential(const UavState& s, const EnvParams& p);

// Drop with reward.planner_path: the path the Dubins planner
// (common/sim/drop_planner.h, DubinsDropPlanner::TimeToGo) still has to fly from
// s to the drop point on the run-in heading, at the airspeed, in metres
// (clipped to [0, diagonal + 2 run_in_leg_m]). It replaces path_m in the
// distance term above: the planner's time to go is the best classical
// estimate of the optimal value there is, and pbrs leaves the optimal policy
// as it is whatever the potential.
double PlannerPath(const UavState& s, const EnvParams& p);

// Reward factors of SPEC 3, each in [0, 1].
double HeadingFactor(double delta_psi);                                              // h
double DistanceFactor(double range_before, double range_after, double step_length);  // q
double ManoeuvreFactor(double ns_over_max, double delta_psi);                        // m

// Everything the model can produce, with a small margin for float rounding:
// per observation component [lo, hi], and the reward range implied by the
// reward configuration (mode, weights, terminal rewards). The replay and the
// learner reject transitions and episodes outside them (Step 5); actions
// are always in [-1, 1].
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
  VecEnv(const EnvParams& params, int num_envs);

  int num_envs() const { return static_cast<int>(states_.size()); }
  int obs_dim() const { return params_.obs_dim(); }
  const EnvParams& params() const { return params_; }

  // Starts a new episode in slot i from the random stream (seed, episode_id);
  // its gusts come from a stream derived from the same pair.
  void Reset(int i, uint64_t seed, uint64_t episode_id);
  // Starts slot i from a given state (tests, replays); with gusts, they are
  // drawn from the stream `gust_seed` names.
  void SetState(int i, const UavState& state, uint64_t gust_seed = 0);
  const UavState& state(int i) const { return states_[static_cast<size_t>(i)]; }
  bool over(int i) const { return over_[static_cast<size_t>(i)] != 0; }

  // Writes the observation of every slot (num_envs x obs_dim, row-major):
  //   turn round  delta_psi / pi, N_s / Ny_max (SPEC 2)
  //   guidance    d_LOS / D_max, delta_psi / pi, N_s / Ny_max (SPEC 2)
  //   drop        d_LOS / D_max, delta_psi / pi, N_s / Ny_max,
  //               wrap(psi_run - psi) / pi, wrap(psi_run - psi_LOS) / pi,
  //               (W_x cos psi + W_z sin psi) / v   (wind along the heading),
  //               (-W_x sin psi + W_z cos psi) / v  (across, > 0 to the right)
  // (SPEC 6), then with observe_planner (drop) the Dubins planner's command
  // for those rows, then the three edge rays with observe_edges.
  // D_max is guidance_max_range_m; N_s the overload of the last step.
  void Observe(float* obs) const;
  void ObserveOne(int i, float* obs) const;

  // Advances every slot by one decision step with actions in [-1, 1] (clipped;
  // a NaN action is treated as 0 and counted in nan_actions()). Slots whose
  // episode is over and that were not Reset are skipped (done = 1, outcome
  // kNone, reward 0).
  void Step(const float* actions, StepOutput* out);

  uint64_t nan_actions() const { return nan_actions_; }

  // The initial condition of an episode, as Reset would draw it: position
  // and heading uniform; the target as its task says (SPEC 2; drop as
  // guidance); then, only if wind_max_mps > 0, the wind's speed and
  // direction; then, for drop, psi_run uniform in [0, 2pi). The draws after
  // the target leave it where it is without them, so the episode with wind
  // starts where the same episode without wind does, and drop's episodes
  // start where guidance's do.
  static UavState InitialState(const EnvParams& p, uint64_t seed, uint64_t episode_id);

 private:
  double Potential(const UavState& s, double delta_psi, double range) const;
  void WriteObservation(const UavState& s, double delta_psi, double range, float* obs) const;
  // One OU step of the gusts of `s` (wind_gusts), from `rng`.
  void AdvanceGusts(UavState* s, Rng* rng) const;

  EnvParams params_;
  std::vector<UavState> states_;
  std::vector<Rng> gust_rngs_;  // one stream per slot, reseeded per episode
  // Heading error, range and pbrs potential of each slot's current state,
  // kept so that each step computes them once (they are the next step's
  // "before" values; drop's planner potential is costly).
  std::vector<double> delta_psi_, range_, phi_;
  std::vector<uint8_t> over_;
  uint64_t nan_actions_ = 0;
};

}  // namespace airdrop
