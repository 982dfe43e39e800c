#include "common/sim/uav_env.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/base/random.h"
#include "common/base/status.h"
#include "common/sim/drop_planner.h"
#include "common/sim/task_defaults.h"

namespace airdrop {
namespace {

// Built once: EnvParams() copies from it. The turn-round task's defaults;
// every other field reads as its schema default (config.proto), as
// config::DefaultConfig(TURN_ROUND) would set it.
const config::RunConfig& DefaultTurnRoundConfig() {
  static const config::RunConfig cfg = [] {
    config::RunConfig c;
    c.set_task(config::TURN_ROUND);
    config::ApplyTaskDefaults(&c);
    return c;
  }();
  return cfg;
}

// The gust stream of an episode is derived from its (seed, episode) stream
// with this id, so it never overlaps the initial-condition stream.
constexpr uint64_t kGustStream = 0x6057ULL;

// DropAimPoint: how fast the aim point slides back behind the drop
// position with the UAV's offset from the run-in line and its distance past
// the drop position. Of 2, 3 and 4, 3 flew best for the controller that
// steers its track straight at the aim point (93.5 % of 1000 episodes of
// seed 4242 with run_in_leg_m = 8 km; README, "The drop task").
constexpr double kAimSlope = 3.0;

// The tightest turn: radius v^2 / (g Ny_max), 1.36 km by default (SPEC 6).
double MinTurnRadius(const EnvParams& p) { return p.speed * p.speed / (p.gravity * p.ny_max); }

// Phi of turn round and guidance (SPEC 3), from the heading error and range
// of the state and its last overload.
double TargetPotential(const EnvParams& p, double delta_psi, double range, double ns) {
  return p.w_heading * HeadingFactor(delta_psi) +
         p.w_manoeuvre * ManoeuvreFactor(ns / p.ny_max, delta_psi) +
         p.w_distance * (1.0 - range / p.guidance_max_range_m);
}

// The observation of state s (uav_env.h, Observe), with its heading error
// and range already computed.
void WriteObservationOf(const EnvParams& p, const UavState& s, double delta_psi, double range,
                        float* obs) {
  const double ns = s.ns;
  if (p.task == config::GUIDANCE) {
    obs[0] = static_cast<float>(range / p.guidance_max_range_m);
    obs[1] = static_cast<float>(delta_psi / kPi);
    obs[2] = static_cast<float>(ns / p.ny_max);
    obs += 3;
  } else if (p.task == config::DROP) {
    // SPEC 6, the layout of uav_env.h (Observe).
    const double psi_los = Azimuth(s.target_x - s.x, s.target_z - s.z);
    const double cos_psi = std::cos(s.psi), sin_psi = std::sin(s.psi);
    obs[0] = static_cast<float>(range / p.guidance_max_range_m);
    obs[1] = static_cast<float>(delta_psi / kPi);
    obs[2] = static_cast<float>(ns / p.ny_max);
    obs[3] = static_cast<float>(WrapPi(s.psi_run - s.psi) / kPi);
    obs[4] = static_cast<float>(WrapPi(s.psi_run - psi_los) / kPi);
    obs[5] = static_cast<float>((s.wind_x * cos_psi + s.wind_z * sin_psi) / p.speed);
    obs[6] = static_cast<float>((-s.wind_x * sin_psi + s.wind_z * cos_psi) / p.speed);
    if (p.observe_planner) {
      obs[7] = static_cast<float>(DubinsDropPlanner(p, {}).Action(obs));
      ++obs;
    }
    obs += 7;
  } else {
    obs[0] = static_cast<float>(delta_psi / kPi);
    obs[1] = static_cast<float>(ns / p.ny_max);
    obs += 2;
  }
  if (p.observe_edges) {
    for (double offset : {0.0, -0.25 * kPi, 0.25 * kPi}) {
      const double d = RayToBoundary(s.x, s.z, s.psi + offset, p.airspace_m);
      obs[0] = static_cast<float>(std::min(1.0, d / p.edge_ray_range_m));
      ++obs;
    }
  }
}

// The farthest the UAV can be from a target inside the airspace: the
// diagonal, plus the one step (at most (v + |W|) T) with which it leaves.
double MaxRange(const EnvParams& p) {
  return p.airspace_m * std::sqrt(2.0) + (p.speed + WindSpeedBound(p)) * p.step_s;
}

// The longest path drop's distance term measures: the range plus twice the
// run-in leg (the aim point's path is at most that; the planner's is
// clipped to it).
double LongestDropPath(const EnvParams& p) { return MaxRange(p) + 2.0 * p.run_in_leg_m; }

}  // namespace

double WrapTwoPi(double angle) {
  // Fast paths: in the simulation the angle is at most one turn out of range.
  if (angle >= 0.0 && angle < kTwoPi) return angle;
  if (angle < 0.0 && angle >= -kTwoPi) {
    const double a = angle + kTwoPi;
    return a < kTwoPi ? a : 0.0;
  }
  if (angle >= kTwoPi && angle < 2.0 * kTwoPi) return angle - kTwoPi;
  double a = std::fmod(angle, kTwoPi);
  if (a < 0) a += kTwoPi;
  if (a >= kTwoPi) a -= kTwoPi;  // fmod of a tiny negative can round to 2pi
  return a;
}

double WrapPi(double angle) {
  double a = (angle > -kTwoPi && angle < kTwoPi) ? angle : std::fmod(angle, kTwoPi);  // (-2pi, 2pi)
  if (a > kPi) a -= kTwoPi;
  if (a <= -kPi) a += kTwoPi;
  return a;
}

double Azimuth(double dx, double dz) { return WrapTwoPi(std::atan2(dz, dx)); }

EnvParams::EnvParams() : EnvParams(DefaultTurnRoundConfig()) {}

EnvParams::EnvParams(const config::RunConfig& cfg)
    : task(cfg.task()),
      airspace_m(cfg.env().airspace_size_m()),
      speed(cfg.env().speed_mps()),
      ny_max(cfg.env().ny_max_g()),
      gravity(cfg.env().gravity_mps2()),
      step_s(cfg.env().step_s()),
      win_heading_rad(cfg.env().win_heading_deg() * kPi / 180.0),
      turn_round_min_target_m(cfg.env().turn_round_min_target_m()),
      drop_radius_m(cfg.env().drop_radius_m()),
      guidance_min_range_m(cfg.env().guidance_min_range_m()),
      guidance_max_range_m(cfg.env().guidance_max_range_m()),
      max_steps(cfg.env().max_steps()),
      wind_min_mps(cfg.env().wind_min_mps()),
      wind_max_mps(cfg.env().wind_max_mps()),
      wind_gusts(cfg.env().wind_gusts()),
      gust_kappa(cfg.env().wind_gust_kappa()),
      gust_sigma_mps(cfg.env().wind_gust_sigma_mps()),
      gust_max_mps(cfg.env().wind_gust_max_mps()),
      run_in_tolerance_rad(cfg.env().run_in_tolerance_deg() * kPi / 180.0),
      reward_mode(cfg.reward().mode()),
      win_reward(cfg.reward().win_reward()),
      w_heading(cfg.reward().w_heading()),
      w_distance(cfg.reward().w_distance()),
      w_manoeuvre(cfg.reward().w_manoeuvre()),
      w_smoothness(cfg.reward().w_smoothness()),
      out_of_bounds_penalty(cfg.reward().out_of_bounds_penalty()),
      run_in_leg_m(cfg.reward().run_in_leg_m()),
      planner_path(cfg.reward().planner_path()),
      observe_edges(cfg.env().observe_edges()),
      observe_planner(cfg.env().observe_planner()),
      edge_ray_range_m(cfg.env().edge_ray_range_m()),
      gamma(cfg.agent().gamma()),
      action_repeat(cfg.agent().action_repeat()) {}

EnvParams EnvParams::FromConfig(const config::RunConfig& cfg) { return EnvParams(cfg); }

EnvParams EnvParams::ForEvaluation(const config::RunConfig& cfg) {
  EnvParams p = FromConfig(cfg);
  if (cfg.eval().action_repeat() > 0) p.action_repeat = cfg.eval().action_repeat();
  return p;
}

int EnvParams::obs_dim() const {
  return config::ObservationDim(task, observe_edges, observe_planner);
}

UavState Propagate(const UavState& s, double ns, const EnvParams& p) {
  // Constant speed v and turn rate w = g ns / v over T: the heading sweeps
  // d = w T. The chord of the arc has length v T sinc(d/2) and points along
  // the mean heading psi + d/2; sinc keeps this exact and smooth as d -> 0.
  const double sweep = p.gravity * ns / p.speed * p.step_s;
  const double half = 0.5 * sweep;
  const double sinc = std::abs(half) < 1e-6 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  const double chord = p.speed * p.step_s * sinc;
  const double mean_heading = s.psi + half;
  UavState n = s;
  // + 0.0 when there is no wind: bit for bit the step without wind.
  n.x = s.x + chord * std::cos(mean_heading) + s.wind_x * p.step_s;
  n.z = s.z + chord * std::sin(mean_heading) + s.wind_z * p.step_s;
  n.psi = WrapTwoPi(s.psi + sweep);
  n.ns = ns;
  return n;
}

double RayToBoundary(double x, double z, double psi, double size) {
  if (x < 0 || x > size || z < 0 || z > size) return 0.0;
  const double dx = std::cos(psi), dz = std::sin(psi);
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (size - x) / dx);
  if (dx < -1e-12) t = std::min(t, -x / dx);
  if (dz > 1e-12) t = std::min(t, (size - z) / dz);
  if (dz < -1e-12) t = std::min(t, -z / dz);
  return t;
}

double HeadingError(const UavState& s) {
  return WrapPi(Azimuth(s.target_x - s.x, s.target_z - s.z) - s.psi);
}

double RangeToTarget(const UavState& s) { return std::hypot(s.target_x - s.x, s.target_z - s.z); }

double GroundTrack(double psi, double wind_x, double wind_z, double speed) {
  return Azimuth(speed * std::cos(psi) + wind_x, speed * std::sin(psi) + wind_z);
}

double GroundTrack(const UavState& s, const EnvParams& p) {
  return GroundTrack(s.psi, s.wind_x, s.wind_z, p.speed);
}

bool IsDropWin(const UavState& s, const EnvParams& p) {
  return RangeToTarget(s) <= p.drop_radius_m &&
         std::abs(WrapPi(GroundTrack(s, p) - s.psi_run)) <= p.run_in_tolerance_rad;
}

double WindSpeedBound(const EnvParams& p) {
  return p.wind_max_mps + (p.wind_gusts ? std::sqrt(2.0) * p.gust_max_mps : 0.0);
}

DropAim DropAimPoint(const UavState& s, const EnvParams& p) {
  const double run_x = std::cos(s.psi_run), run_z = std::sin(s.psi_run);
  const double to_drop_x = s.target_x - s.x, to_drop_z = s.target_z - s.z;
  const double behind = to_drop_x * run_x + to_drop_z * run_z;            // b
  const double offset = std::abs(to_drop_z * run_x - to_drop_x * run_z);  // |e|
  const double back =
      std::clamp(std::max({behind - MinTurnRadius(p), kAimSlope * offset, -kAimSlope * behind}),
                 0.0, p.run_in_leg_m);
  DropAim aim;
  aim.x = s.target_x - back * run_x;
  aim.z = s.target_z - back * run_z;
  aim.path_m = std::hypot(aim.x - s.x, aim.z - s.z) + back;
  return aim;
}

double PlannerPath(const UavState& s, const EnvParams& p) {
  // The planner reads the drop observation; its time to go is flown at the
  // airspeed. Clipped to the bound of the aim point's path (ValueBoundsOf).
  EnvParams drop = p;
  drop.observe_edges = false;
  drop.observe_planner = false;
  float obs[kDropPlannerObservationRows];
  WriteObservationOf(drop, s, HeadingError(s), RangeToTarget(s), obs);
  double time = DubinsDropPlanner(p, {}).TimeToGo(obs);
  // The planner flies to the drop point itself: a UAV a few metres off its
  // line on short final would need a loop. Drop wins inside the drop radius
  // on a track within the tolerance, so a straight flight on the present
  // track into the drop radius counts too, and the path ends where a win
  // does.
  const double track = GroundTrack(s, p);
  if (std::abs(WrapPi(track - s.psi_run)) <= p.run_in_tolerance_rad) {
    const double ux = std::cos(track), uz = std::sin(track);
    const double rx = s.target_x - s.x, rz = s.target_z - s.z;
    const double along = rx * ux + rz * uz;
    const double miss = std::abs(rx * uz - rz * ux);
    if (along > 0.0 && miss < p.drop_radius_m) {
      const double ground_speed =
          std::hypot(p.speed * std::cos(s.psi) + s.wind_x, p.speed * std::sin(s.psi) + s.wind_z);
      const double into_radius =
          std::max(0.0, along - std::sqrt(p.drop_radius_m * p.drop_radius_m - miss * miss));
      time = std::min(time, into_radius / ground_speed);
    }
  }
  return std::clamp(time * p.speed, 0.0, LongestDropPath(p));
}

double ShapingPotential(const UavState& s, const EnvParams& p) {
  if (p.task != config::DROP) {
    return TargetPotential(p, HeadingError(s), RangeToTarget(s), s.ns);
  }
  // Drop: guidance's three factors, for the aim point instead of the drop
  // position, so that each stays in [0, 1] (the distance term in
  // [1 - (diagonal + 2 run_in_leg_m) / D_max, 1]) and guidance's measured
  // weights keep their meaning.
  const DropAim aim = DropAimPoint(s, p);
  const double aim_error = WrapPi(Azimuth(aim.x - s.x, aim.z - s.z) - GroundTrack(s, p));
  const double path_m = p.planner_path ? PlannerPath(s, p) : aim.path_m;
  return p.w_heading * HeadingFactor(aim_error) +
         p.w_manoeuvre * ManoeuvreFactor(s.ns / p.ny_max, aim_error) +
         p.w_distance * (1.0 - path_m / p.guidance_max_range_m);
}

double HeadingFactor(double delta_psi) {  // Eq. 15, first term
  return std::clamp((kPi - std::abs(delta_psi)) / kPi, 0.0, 1.0);
}

double DistanceFactor(double range_before, double range_after, double step_length) {  // Eq. 16-17
  return std::clamp(((range_before - range_after) / step_length + 1.0) * 0.5, 0.0, 1.0);
}

double ManoeuvreFactor(double ns_over_max, double delta_psi) {
  // Eq. 15/16 second term, as SPEC 3 reads it: reward an overload
  // proportional to, and in the direction of, the heading error.
  return std::clamp(1.0 - std::abs(ns_over_max - delta_psi / kPi) * 0.5, 0.0, 1.0);
}

ValueBounds ValueBoundsOf(const EnvParams& p) {
  ValueBounds b;
  constexpr float kMargin = 1e-4f;
  auto add = [&](double lo, double hi) {
    b.obs_lo.push_back(static_cast<float>(lo) - kMargin);
    b.obs_hi.push_back(static_cast<float>(hi) + kMargin);
  };
  const double max_range = MaxRange(p);
  const bool guidance = p.task == config::GUIDANCE;
  const bool drop = p.task == config::DROP;
  if (guidance || drop) add(0.0, max_range / p.guidance_max_range_m);
  add(-1.0, 1.0);  // delta_psi / pi
  add(-1.0, 1.0);  // ns / ny_max
  if (drop) {
    add(-1.0, 1.0);  // wrap(psi_run - psi) / pi
    add(-1.0, 1.0);  // wrap(psi_run - psi_LOS) / pi
    const double wind = WindSpeedBound(p) / p.speed;
    add(-wind, wind);                       // wind along the heading / v
    add(-wind, wind);                       // wind across the heading / v
    if (p.observe_planner) add(-1.0, 1.0);  // the planner's command
  }
  if (p.observe_edges) {
    for (int i = 0; i < 3; ++i) add(0.0, 1.0);
  }
  // Shaping: each factor is in [0, 1] but the pbrs distance term, which is
  // in [1 - longest / guidance_max_range, 1]: the range to the target, or
  // drop's suggested path (at most the range plus twice run_in_leg_m).
  auto term = [](double w, double lo, double hi, double* sum_lo, double* sum_hi) {
    *sum_lo += std::min(w * lo, w * hi);
    *sum_hi += std::max(w * lo, w * hi);
  };
  double lo = 0, hi = 0;
  if (p.reward_mode == config::PBRS) {
    const double longest = drop ? LongestDropPath(p) : max_range;
    double phi_lo = 0, phi_hi = 0;
    term(p.w_heading, 0, 1, &phi_lo, &phi_hi);
    term(p.w_manoeuvre, 0, 1, &phi_lo, &phi_hi);
    term(p.w_distance, 1.0 - longest / p.guidance_max_range_m, 1, &phi_lo, &phi_hi);
    // gamma * phi' - phi, phi' = 0 at a terminal state.
    lo = p.gamma * std::min(phi_lo, 0.0) - phi_hi;
    hi = p.gamma * std::max(phi_hi, 0.0) - phi_lo;
  } else if (p.reward_mode == config::PROGRESS) {
    // w_d (P - P') / (v T), P in [0, longest].
    const double most = LongestDropPath(p) / (p.speed * p.step_s);
    term(p.w_distance, -most, most, &lo, &hi);
  } else {  // paper: each task's own factors (SPEC 3, Eqs. 15 and 16)
    term(guidance ? p.w_distance : p.w_heading, 0, 1, &lo, &hi);
    term(p.w_manoeuvre, 0, 1, &lo, &hi);
  }
  term(-p.w_smoothness, 0, 1, &lo, &hi);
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
      states_(static_cast<size_t>(num_envs)),
      delta_psi_(static_cast<size_t>(num_envs), 0.0),
      range_(static_cast<size_t>(num_envs), 0.0),
      phi_(static_cast<size_t>(num_envs), 0.0),
      over_(static_cast<size_t>(num_envs), 1) {
  AIRDROP_CHECK(num_envs >= 1);
  // Drop has no paper shaping (config_validate.cc refuses the mode).
  AIRDROP_CHECK(!(params_.task == config::DROP && params_.reward_mode == config::PAPER));
  AIRDROP_CHECK(params_.task == config::DROP || params_.reward_mode != config::PROGRESS);
  // One gust stream per slot, seeded by each Reset / SetState.
  gust_rngs_.resize(static_cast<size_t>(num_envs));
}

UavState VecEnv::InitialState(const EnvParams& p, uint64_t seed, uint64_t episode_id) {
  Rng rng(seed, episode_id);
  UavState s;
  s.x = rng.Uniform(0.0, p.airspace_m);
  s.z = rng.Uniform(0.0, p.airspace_m);
  s.psi = rng.Uniform(0.0, kTwoPi);
  s.ns = 0.0;
  // SPEC 6: drop starts as guidance does.
  const bool guidance = p.task == config::GUIDANCE || p.task == config::DROP;
  const double lo = guidance ? p.guidance_min_range_m : p.turn_round_min_target_m;
  const double hi = guidance ? p.guidance_max_range_m : 1e300;
  // Rejection sampling keeps the target uniform over the admissible region.
  for (int attempt = 0;; ++attempt) {
    s.target_x = rng.Uniform(0.0, p.airspace_m);
    s.target_z = rng.Uniform(0.0, p.airspace_m);
    const double d = RangeToTarget(s);
    if (d >= lo && d <= hi) break;
    if (attempt > 100000) {  // the configuration makes the region (nearly) empty
      AIRDROP_CHECK(false && "no admissible target position: check env ranges");
    }
  }
  // After the target, and only when there can be wind, so that the draws
  // above (and SPEC 2's episodes without wind) are as they were.
  if (p.wind_max_mps > 0.0) {
    const double speed = rng.Uniform(p.wind_min_mps, p.wind_max_mps);
    const double towards = rng.Uniform(0.0, kTwoPi);
    s.wind_mean_x = speed * std::cos(towards);
    s.wind_mean_z = speed * std::sin(towards);
    s.wind_x = s.wind_mean_x;  // gusts start at 0
    s.wind_z = s.wind_mean_z;
  }
  if (p.task == config::DROP) s.psi_run = rng.Uniform(0.0, kTwoPi);
  s.steps = 0;
  return s;
}

void VecEnv::Reset(int i, uint64_t seed, uint64_t episode_id) {
  SetState(i, InitialState(params_, seed, episode_id), DeriveSeed(seed, episode_id));
}

void VecEnv::SetState(int i, const UavState& state, uint64_t gust_seed) {
  gust_rngs_[static_cast<size_t>(i)] = Rng(gust_seed, kGustStream);
  states_[static_cast<size_t>(i)] = state;
  delta_psi_[static_cast<size_t>(i)] = HeadingError(state);
  range_[static_cast<size_t>(i)] = RangeToTarget(state);
  phi_[static_cast<size_t>(i)] =
      params_.reward_mode == config::PAPER
          ? 0.0
          : Potential(state, delta_psi_[static_cast<size_t>(i)], range_[static_cast<size_t>(i)]);
  over_[static_cast<size_t>(i)] = 0;
}

void VecEnv::WriteObservation(const UavState& s, double delta_psi, double range, float* obs) const {
  WriteObservationOf(params_, s, delta_psi, range, obs);
}

void VecEnv::ObserveOne(int i, float* obs) const {
  const size_t si = static_cast<size_t>(i);
  WriteObservation(states_[si], delta_psi_[si], range_[si], obs);
}

void VecEnv::Observe(float* obs) const {
  const int dim = obs_dim();
  for (int i = 0; i < num_envs(); ++i) ObserveOne(i, obs + static_cast<ptrdiff_t>(i) * dim);
}

double VecEnv::Potential(const UavState& s, double delta_psi, double range) const {
  // Phi for pbrs, built from the same factors as F (SPEC 3); turn round and
  // guidance reuse the step's heading error and range. Progress: the
  // planner's path.
  if (params_.reward_mode == config::PROGRESS) return PlannerPath(s, params_);
  return params_.task == config::DROP ? ShapingPotential(s, params_)
                                      : TargetPotential(params_, delta_psi, range, s.ns);
}

void VecEnv::AdvanceGusts(UavState* s, Rng* rng) const {
  // SPEC 6's OU process per component, dt = one step, mean 0:
  // g <- g - kappa g + sigma N(0, 1); clipped so that the wind stays within
  // WindSpeedBound (what the replay accepts).
  const double keep = 1.0 - params_.gust_kappa;
  const double limit = params_.gust_max_mps;
  s->gust_x = std::clamp(keep * s->gust_x + params_.gust_sigma_mps * rng->Normal(), -limit, limit);
  s->gust_z = std::clamp(keep * s->gust_z + params_.gust_sigma_mps * rng->Normal(), -limit, limit);
  s->wind_x = s->wind_mean_x + s->gust_x;
  s->wind_z = s->wind_mean_z + s->gust_z;
}

void VecEnv::Step(const float* actions, StepOutput* out) {
  const size_t n = states_.size();
  const int dim = obs_dim();
  out->next_obs.resize(n * static_cast<size_t>(dim));
  out->reward.resize(n);
  out->terminal.resize(n);
  out->done.resize(n);
  out->outcome.resize(n);
  const bool guidance = params_.task == config::GUIDANCE;
  const bool drop = params_.task == config::DROP;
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
    const double delta_psi_before = delta_psi_[i];
    const double range_before = range_[i];
    const double phi_before = phi_[i];

    const UavState next = [&] {
      UavState t = Propagate(s, a * params_.ny_max, params_);
      t.steps = s.steps + 1;
      // The state holds the wind of the step it starts.
      if (params_.wind_gusts) AdvanceGusts(&t, &gust_rngs_[i]);
      return t;
    }();
    const double delta_psi_after = HeadingError(next);
    const double range_after = RangeToTarget(next);

    Outcome outcome = Outcome::kNone;
    const double size = params_.airspace_m;
    if (next.x < 0.0 || next.x > size || next.z < 0.0 || next.z > size) {
      outcome = Outcome::kOutOfBounds;
    } else if (drop       ? IsDropWin(next, params_)
               : guidance ? range_after <= params_.drop_radius_m
                          : std::abs(delta_psi_after) <= params_.win_heading_rad) {
      outcome = Outcome::kWin;
    } else if (next.steps >= params_.max_steps) {
      outcome = Outcome::kTimeout;
    }
    const bool terminal = outcome == Outcome::kWin || outcome == Outcome::kOutOfBounds;

    double shaping;
    if (params_.reward_mode == config::PBRS) {
      // Phi of the absorbing terminal state is 0 (Ng et al. 1999).
      const double phi_after = terminal ? 0.0 : Potential(next, delta_psi_after, range_after);
      shaping = params_.gamma * phi_after - phi_before;
      phi_[i] = phi_after;
    } else if (params_.reward_mode == config::PROGRESS) {
      // The planner's path after the step, also where the episode ends: a
      // win leaves little of it, leaving the airspace the rest unflown.
      const double path_after = PlannerPath(next, params_);
      shaping = params_.w_distance * (phi_before - path_after) / step_length;
      phi_[i] = path_after;
    } else {
      // The paper's shaping, each task with its own factors (SPEC 3): turn
      // round Eq. 15, F = w_h h + w_m m; guidance Eq. 16, F = w_d q + w_m m.
      shaping =
          params_.w_manoeuvre * ManoeuvreFactor(a, delta_psi_before) +
          (guidance ? params_.w_distance * DistanceFactor(range_before, range_after, step_length)
                    : params_.w_heading * HeadingFactor(delta_psi_after));
    }
    // Optional control-effort term (not in the paper): |change of a| / 2.
    const double smoothness_cost = params_.w_smoothness * std::abs(a - s.ns / params_.ny_max) * 0.5;
    const double terminal_reward = outcome == Outcome::kWin ? params_.win_reward
                                   : outcome == Outcome::kOutOfBounds
                                       ? -params_.out_of_bounds_penalty
                                       : 0.0;
    const double reward = shaping - smoothness_cost + terminal_reward;

    s = next;
    delta_psi_[i] = delta_psi_after;
    range_[i] = range_after;
    float* obs = out->next_obs.data() + i * static_cast<size_t>(dim);
    WriteObservation(next, delta_psi_after, range_after, obs);
    out->reward[i] = static_cast<float>(reward);
    out->terminal[i] = terminal ? 1 : 0;
    out->done[i] = outcome != Outcome::kNone ? 1 : 0;
    out->outcome[i] = outcome;
    over_[i] = out->done[i];
  }
}

}  // namespace airdrop
