// Test helper: a small closed-loop simulator of the drop task (spec §6),
// independent of the environment's own drop implementation: Propagate with
// the state's wind, the observation rows of the drop task, the spec §6 win
// rule checked after every step, optional OU gusts. Episodes are drawn from
// (seed, episode) streams, so two policies run on the same seed fly the same
// episodes.
// Thread-safety: free functions of values.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "common/base/random.h"
#include "common/rl/evaluation.h"
#include "common/sim/drop_planner.h"
#include "common/sim/geometry.h"
#include "common/sim/uav_env.h"

namespace airdrop::testing {

struct DropScenario {
  EnvParams params;  // speed, overload, step, airspace, drop radius, d_LOS scale
  double min_range_m = 5000.0;
  double max_range_m = 60000.0;
  double min_wind_mps = 0.0;
  double max_wind_mps = 15.0;
  bool gusts = false;  // OU per wind component around the episode's wind
  double gust_kappa = 0.1;
  double gust_sigma_mps = 1.0;
  double win_track_rad = 10.0 * kPi / 180.0;
  int max_steps = 1500;
};

// The initial state: position and heading uniform, the drop point uniform in
// the airspace within [min_range, max_range], psi_run uniform, the wind's
// speed uniform in [min_wind, max_wind] and its direction uniform.
inline UavState DropInitialState(const DropScenario& sc, uint64_t seed, uint64_t episode) {
  Rng rng(seed, episode);
  const double size = sc.params.airspace_m;
  UavState s;
  s.x = rng.Uniform(0.0, size);
  s.z = rng.Uniform(0.0, size);
  s.psi = rng.Uniform(0.0, kTwoPi);
  for (;;) {
    s.target_x = rng.Uniform(0.0, size);
    s.target_z = rng.Uniform(0.0, size);
    const double d = RangeToTarget(s);
    if (d >= sc.min_range_m && d <= sc.max_range_m) break;
  }
  s.psi_run = rng.Uniform(0.0, kTwoPi);
  const double wind_speed = rng.Uniform(sc.min_wind_mps, sc.max_wind_mps);
  const double wind_direction = rng.Uniform(0.0, kTwoPi);
  s.wind_x = wind_speed * std::cos(wind_direction);
  s.wind_z = wind_speed * std::sin(wind_direction);
  return s;
}

// The drop task's observation rows (spec §6) of a state.
inline void WriteDropObservation(const UavState& s, const EnvParams& p, float* obs) {
  const double psi_los = Azimuth(s.target_x - s.x, s.target_z - s.z);
  obs[0] = static_cast<float>(RangeToTarget(s) / p.guidance_max_range_m);
  obs[1] = static_cast<float>(WrapPi(psi_los - s.psi) / kPi);
  obs[2] = static_cast<float>(s.ns / p.ny_max);
  obs[3] = static_cast<float>(WrapPi(s.psi_run - s.psi) / kPi);
  obs[4] = static_cast<float>(WrapPi(s.psi_run - psi_los) / kPi);
  obs[5] = static_cast<float>((s.wind_x * std::cos(s.psi) + s.wind_z * std::sin(s.psi)) / p.speed);
  obs[6] = static_cast<float>((-s.wind_x * std::sin(s.psi) + s.wind_z * std::cos(s.psi)) / p.speed);
}

inline bool DropWon(const UavState& s, const DropScenario& sc) {
  if (RangeToTarget(s) > sc.params.drop_radius_m) return false;
  const double track = GroundTrack(s.psi, s.wind_x, s.wind_z, sc.params.speed);
  return std::abs(WrapPi(track - s.psi_run)) <= sc.win_track_rad;
}

// An episode's outcome in an unbounded plane (kWin or kTimeout), and whether
// it left the airspace before that: under spec §6 such an episode is lost
// there (kOutOfBounds), which bounded_outcome() gives.
struct DropEpisodeResult {
  Outcome outcome = Outcome::kNone;
  bool left_airspace = false;
  int steps = 0;
  double wind_speed = 0;     // of the episode's (mean) wind
  double action_change = 0;  // sum of |a_t - a_{t-1}|
  Outcome bounded_outcome() const { return left_airspace ? Outcome::kOutOfBounds : outcome; }
};

struct DropRunResult {
  std::vector<DropEpisodeResult> episodes;

  // The fraction of episodes won, in the unbounded plane or under spec §6's
  // airspace rule.
  double win_rate(bool bounded) const {
    int wins = 0;
    for (const DropEpisodeResult& e : episodes) {
      wins += (bounded ? e.bounded_outcome() : e.outcome) == Outcome::kWin ? 1 : 0;
    }
    return episodes.empty() ? 0.0
                            : static_cast<double>(wins) / static_cast<double>(episodes.size());
  }
  double mean_steps_to_win() const {
    double sum = 0;
    int wins = 0;
    for (const DropEpisodeResult& e : episodes) {
      if (e.outcome == Outcome::kWin) {
        sum += e.steps;
        ++wins;
      }
    }
    return wins ? sum / wins : 0.0;
  }
  double mean_abs_action_change() const {
    double sum = 0, steps = 0;
    for (const DropEpisodeResult& e : episodes) {
      sum += e.action_change;
      steps += e.steps;
    }
    return steps > 0 ? sum / steps : 0.0;
  }
};

// Flies `episodes` episodes side by side, the policy seeing all the running
// ones as one batch. The plane is unbounded (the planner cannot see the
// airspace's edges), and leaving the airspace is recorded, not terminal, so
// that one run gives both win rates.
inline DropRunResult RunDropEpisodes(const DropScenario& sc, const BatchPolicy& policy,
                                     int episodes, uint64_t seed) {
  constexpr int kRows = kDropPlannerObservationRows;
  const size_t n = static_cast<size_t>(episodes);
  std::vector<UavState> states(n);
  std::vector<double> base_x(n), base_z(n);
  std::vector<Rng> gust_rngs;
  std::vector<float> previous(n, 0.0f);
  DropRunResult result;
  result.episodes.resize(n);
  for (size_t i = 0; i < n; ++i) {
    states[i] = DropInitialState(sc, seed, i);
    base_x[i] = states[i].wind_x;
    base_z[i] = states[i].wind_z;
    result.episodes[i].wind_speed = std::hypot(base_x[i], base_z[i]);
    gust_rngs.emplace_back(seed ^ 0x9E3779B97F4A7C15ULL, i);
  }
  std::vector<size_t> running(n);
  for (size_t i = 0; i < n; ++i) running[i] = i;
  std::vector<float> obs(n * kRows), actions(n);
  while (!running.empty()) {
    for (size_t k = 0; k < running.size(); ++k) {
      WriteDropObservation(states[running[k]], sc.params, obs.data() + k * kRows);
    }
    policy(ConstMatrixMap(obs.data(), kRows, static_cast<Eigen::Index>(running.size())),
           actions.data());
    std::vector<size_t> still;
    for (size_t k = 0; k < running.size(); ++k) {
      const size_t i = running[k];
      UavState& s = states[i];
      DropEpisodeResult& r = result.episodes[i];
      const double a = std::clamp(static_cast<double>(actions[k]), -1.0, 1.0);
      r.action_change += std::abs(a - previous[i]);
      previous[i] = static_cast<float>(a);
      s = Propagate(s, a * sc.params.ny_max, sc.params);
      ++s.steps;
      if (sc.gusts) {
        Rng& g = gust_rngs[i];
        s.wind_x += sc.gust_kappa * (base_x[i] - s.wind_x) + sc.gust_sigma_mps * g.Normal();
        s.wind_z += sc.gust_kappa * (base_z[i] - s.wind_z) + sc.gust_sigma_mps * g.Normal();
      }
      const double size = sc.params.airspace_m;
      if (s.x < 0.0 || s.x > size || s.z < 0.0 || s.z > size) r.left_airspace = true;
      if (DropWon(s, sc)) {
        r.outcome = Outcome::kWin;
      } else if (s.steps >= sc.max_steps) {
        r.outcome = Outcome::kTimeout;
      }
      r.steps = s.steps;
      if (r.outcome == Outcome::kNone) still.push_back(i);
    }
    running.swap(still);
  }
  return result;
}

}  // namespace airdrop::testing
