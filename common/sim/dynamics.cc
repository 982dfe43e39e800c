#include "common/sim/dynamics.h"

#include <cmath>

#include "common/sim/geometry.h"

namespace airdrop {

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

double WindSpeedBound(const EnvParams& p) {
  return p.wind_max_mps + (p.wind_gusts ? std::sqrt(2.0) * p.gust_max_mps : 0.0);
}

double MaxRange(const EnvParams& p) {
  return p.airspace_m * std::sqrt(2.0) + (p.speed + WindSpeedBound(p)) * p.step_s;
}

double MinTurnRadius(const EnvParams& p) { return p.speed * p.speed / (p.gravity * p.ny_max); }

void DrawWind(const EnvParams& p, Rng* rng, UavState* s) {
  // Only when there can be wind, so that the draws before it (and spec §2's
  // episodes without wind) are as they were.
  if (p.wind_max_mps > 0.0) {
    const double speed = rng->Uniform(p.wind_min_mps, p.wind_max_mps);
    const double towards = rng->Uniform(0.0, kTwoPi);
    s->wind_mean_x = speed * std::cos(towards);
    s->wind_mean_z = speed * std::sin(towards);
    s->wind_x = s->wind_mean_x;  // gusts start at 0
    s->wind_z = s->wind_mean_z;
  }
}

void AdvanceGusts(const EnvParams& p, Rng* rng, UavState* s) {
  // spec §6's OU process per component, dt = one step, mean 0:
  // g <- g - kappa g + sigma N(0, 1); clipped so that the wind stays within
  // WindSpeedBound (what the replay accepts).
  const double keep = 1.0 - p.gust_kappa;
  const double limit = p.gust_max_mps;
  s->gust_x = std::clamp(keep * s->gust_x + p.gust_sigma_mps * rng->Normal(), -limit, limit);
  s->gust_z = std::clamp(keep * s->gust_z + p.gust_sigma_mps * rng->Normal(), -limit, limit);
  s->wind_x = s->wind_mean_x + s->gust_x;
  s->wind_z = s->wind_mean_z + s->gust_z;
}

}  // namespace airdrop
