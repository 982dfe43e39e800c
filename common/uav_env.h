// The UAV airdrop environment of SPEC sections 1-3: a constant-speed 3-DoF
// point mass in a square airspace, integrated exactly over each decision step
// (a circular arc for constant overload), with the two tasks of the paper
// (turn round, guidance), their observations, win/loss rules and shaped
// rewards (modes `paper` and `pbrs`).
//
// VecEnv steps many independent episodes at once, struct-of-arrays, so one
// call amortises the per-step work. Each episode's initial condition is drawn
// from its own random stream (seed, episode id), so an episode can be replayed
// bit-for-bit regardless of how many environments run beside it.
//
// Thread-safety: a VecEnv is a value type; distinct objects may be used from
// distinct threads, one object must not be used concurrently.
#pragma once

#include <cstdint>
#include <vector>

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
  // Reward (SPEC section 3). In `paper` mode each task adds its own factors
  // only: turn round w_heading and w_manoeuvre (Eq. 15), guidance w_distance
  // and w_manoeuvre (Eq. 16); `pbrs` builds Phi from all three.
  config::RewardMode reward_mode{};
  double win_reward = 0;
  double w_heading = 0;
  double w_distance = 0;
  double w_manoeuvre = 0;
  double w_smoothness = 0;
  double out_of_bounds_penalty = 0;
  bool observe_edges = false;
  double edge_ray_range_m = 0;
  double gamma = 0;  // needed by pbrs

  int obs_dim() const;

 private:
  explicit EnvParams(const config::RunConfig& cfg);
};

// The physical state of one UAV and its target.
struct UavState {
  double x = 0, z = 0;  // m, x North, z East
  double psi = 0;       // azimuth, [0, 2pi)
  double ns = 0;        // overload applied in the last step, g
  double target_x = 0, target_z = 0;
  // The wind's velocity (m/s; the air mass moves towards +x North, +z East)
  // and, for the drop task, the required run-in heading (SPEC 6). Zero wind
  // (the default, and the guidance and turn-round tasks unless configured)
  // leaves every step exactly as without it.
  double wind_x = 0, wind_z = 0;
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
  double reward_lo = 0, reward_hi = 0;  // one step's, terminal reward included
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

  // Starts a new episode in slot i from the random stream (seed, episode_id).
  void Reset(int i, uint64_t seed, uint64_t episode_id);
  // Starts slot i from a given state (tests, replays).
  void SetState(int i, const UavState& state);
  const UavState& state(int i) const { return states_[static_cast<size_t>(i)]; }
  bool over(int i) const { return over_[static_cast<size_t>(i)] != 0; }

  // Writes the observation of every slot (num_envs x obs_dim, row-major).
  void Observe(float* obs) const;
  void ObserveOne(int i, float* obs) const;

  // Advances every slot by one decision step with actions in [-1, 1] (clipped;
  // a NaN action is treated as 0 and counted in nan_actions()). Slots whose
  // episode is over and that were not Reset are skipped (done = 1, outcome
  // kNone, reward 0).
  void Step(const float* actions, StepOutput* out);

  uint64_t nan_actions() const { return nan_actions_; }

  // The initial condition of an episode, as Reset would draw it.
  static UavState InitialState(const EnvParams& p, uint64_t seed, uint64_t episode_id);

 private:
  double Potential(double delta_psi, double range, double ns) const;
  void WriteObservation(const UavState& s, double delta_psi, double range, float* obs) const;

  EnvParams params_;
  std::vector<UavState> states_;
  // Heading error and range of each slot's current state, kept so that each
  // step computes them once (they are the next step's "before" values).
  std::vector<double> delta_psi_, range_;
  std::vector<uint8_t> over_;
  uint64_t nan_actions_ = 0;
};

}  // namespace airdrop
