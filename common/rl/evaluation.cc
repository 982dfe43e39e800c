#include "common/rl/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace airdrop {

WilsonInterval Wilson95(int64_t wins, int64_t trials) {
  if (trials <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054;
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(wins) / n;
  const double denom = 1.0 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::string EvalResult::ToJson() const {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "{\"episodes\": %lld, \"wins\": %lld, \"win_rate\": %.6f, \"ci95\": [%.6f, %.6f], "
                "\"out_of_bounds\": %lld, \"timeouts\": %lld, \"mean_steps_to_win\": %.3f, "
                "\"mean_reward\": %.6f, \"mean_abs_action_change\": %.5f",
                static_cast<long long>(episodes), static_cast<long long>(wins), win_rate, ci95.lo,
                ci95.hi, static_cast<long long>(out_of_bounds), static_cast<long long>(timeouts),
                mean_steps_to_win, mean_reward, mean_abs_action_change);
  std::string json = buf;
  if (!wind_bands.empty()) {
    json += ", \"wind_bands\": [";
    for (size_t i = 0; i < wind_bands.size(); ++i) {
      const WindBand& band = wind_bands[i];
      std::snprintf(buf, sizeof(buf),
                    "%s{\"lo_mps\": %g, \"hi_mps\": %g, \"episodes\": %lld, \"wins\": %lld, "
                    "\"win_rate\": %.6f, \"mean_steps_to_win\": %.3f}",
                    i > 0 ? ", " : "", band.lo_mps, band.hi_mps,
                    static_cast<long long>(band.episodes), static_cast<long long>(band.wins),
                    band.win_rate, band.mean_steps_to_win);
      json += buf;
    }
    json += "]";
  }
  return json + "}";
}

EvalResult Evaluate(const EnvParams& params, const EvalOptions& options,
                    const BatchPolicy& policy) {
  const int width = std::max(1, std::min(options.vector_width, options.episodes));
  VecEnv env(params, width);
  const int dim = env.obs_dim();
  std::vector<float> obs(static_cast<size_t>(width) * static_cast<size_t>(dim));
  std::vector<float> actions(static_cast<size_t>(width));
  std::vector<int64_t> slot_episode(static_cast<size_t>(width), -1);
  std::vector<double> slot_reward(static_cast<size_t>(width), 0.0);
  std::vector<int> slot_trace(static_cast<size_t>(width), -1);
  EvalResult result;
  // spec §6: bands of kWindBandMps up to the strongest mean wind.
  const int bands = params.wind_max_mps > 0.0
                        ? static_cast<int>(std::ceil(params.wind_max_mps / kWindBandMps))
                        : 0;
  for (int k = 0; k < bands; ++k) {
    WindBand band;
    band.lo_mps = kWindBandMps * k;
    band.hi_mps = std::min(params.wind_max_mps, kWindBandMps * (k + 1));
    result.wind_bands.push_back(band);
  }
  std::vector<int> slot_band(static_cast<size_t>(width), 0);
  std::vector<double> band_steps(static_cast<size_t>(bands), 0.0);
  result.traces.resize(
      static_cast<size_t>(std::max(0, std::min(options.trace_episodes, options.episodes))));

  int64_t next_episode = 0;
  auto start = [&](int slot) {
    if (next_episode >= options.episodes) return;
    const int64_t e = next_episode++;
    env.Reset(slot, options.seed, static_cast<uint64_t>(e));
    slot_episode[static_cast<size_t>(slot)] = e;
    slot_reward[static_cast<size_t>(slot)] = 0.0;
    if (bands > 0) {
      const UavState& s = env.state(slot);
      const double speed = std::hypot(s.wind_mean_x, s.wind_mean_z);
      slot_band[static_cast<size_t>(slot)] =
          std::clamp(static_cast<int>(speed / kWindBandMps), 0, bands - 1);
    }
    slot_trace[static_cast<size_t>(slot)] =
        e < static_cast<int64_t>(result.traces.size()) ? static_cast<int>(e) : -1;
    if (slot_trace[static_cast<size_t>(slot)] >= 0) {
      EpisodeTrace& t = result.traces[static_cast<size_t>(e)];
      t.episode = static_cast<uint64_t>(e);
      t.states.push_back(env.state(slot));
    }
  };
  for (int i = 0; i < width; ++i) start(i);

  StepOutput out;
  double steps_to_win = 0;
  double total_reward = 0;
  double action_change = 0;
  int64_t action_steps = 0;
  std::vector<float> previous_action(static_cast<size_t>(width), 0.0f);
  int active = width;
  // Action repeat (params.action_repeat = k, agent.action_repeat): the
  // policy decides at an episode's steps 0, k, 2k, ... and holds the action
  // in between, as in training.
  const int repeat = std::max(1, params.action_repeat);
  std::vector<float> held(static_cast<size_t>(width), 0.0f);
  while (active > 0) {
    env.Observe(obs.data());
    policy(ConstMatrixMap(obs.data(), dim, width), actions.data());
    if (repeat > 1) {
      for (int i = 0; i < width; ++i) {
        const size_t si = static_cast<size_t>(i);
        if (IsDecisionStep(env.state(i), params)) {
          held[si] = actions[si];
        } else {
          actions[si] = held[si];
        }
      }
    }
    env.Step(actions.data(), &out);
    active = 0;
    for (int i = 0; i < width; ++i) {
      const size_t si = static_cast<size_t>(i);
      if (slot_episode[si] < 0) continue;
      slot_reward[si] += out.reward[si];
      {
        const float a = std::clamp(actions[si], -1.0f, 1.0f);
        // The first step's change is measured from the initial overload 0.
        action_change += std::abs(a - (env.state(i).steps == 1 ? 0.0f : previous_action[si]));
        previous_action[si] = a;
        ++action_steps;
      }
      if (slot_trace[si] >= 0) {
        EpisodeTrace& t = result.traces[static_cast<size_t>(slot_trace[si])];
        t.states.push_back(env.state(i));
        t.actions.push_back(std::clamp(actions[si], -1.0f, 1.0f));
        t.rewards.push_back(out.reward[si]);
        if (out.done[si]) t.outcome = out.outcome[si];
      }
      if (out.done[si]) {
        ++result.episodes;
        total_reward += slot_reward[si];
        if (bands > 0) {
          WindBand& band = result.wind_bands[static_cast<size_t>(slot_band[si])];
          ++band.episodes;
          if (out.outcome[si] == Outcome::kWin) {
            ++band.wins;
            band_steps[static_cast<size_t>(slot_band[si])] += env.state(i).steps;
          }
        }
        switch (out.outcome[si]) {
          case Outcome::kWin:
            ++result.wins;
            steps_to_win += env.state(i).steps;
            break;
          case Outcome::kOutOfBounds:
            ++result.out_of_bounds;
            break;
          default:
            ++result.timeouts;
            break;
        }
        slot_episode[si] = -1;
        start(i);
      }
      if (slot_episode[si] >= 0) ++active;
    }
  }
  result.win_rate = result.episodes
                        ? static_cast<double>(result.wins) / static_cast<double>(result.episodes)
                        : 0.0;
  result.ci95 = Wilson95(result.wins, result.episodes);
  result.mean_steps_to_win = result.wins ? steps_to_win / static_cast<double>(result.wins) : 0.0;
  result.mean_reward = result.episodes ? total_reward / static_cast<double>(result.episodes) : 0.0;
  result.mean_abs_action_change =
      action_steps ? action_change / static_cast<double>(action_steps) : 0.0;
  for (int k = 0; k < bands; ++k) {
    WindBand& band = result.wind_bands[static_cast<size_t>(k)];
    band.win_rate =
        band.episodes ? static_cast<double>(band.wins) / static_cast<double>(band.episodes) : 0.0;
    band.mean_steps_to_win =
        band.wins ? band_steps[static_cast<size_t>(k)] / static_cast<double>(band.wins) : 0.0;
  }
  return result;
}

BatchPolicy MlpPolicy(Mlp* actor) {
  return [actor](const ConstMatrixMap& obs, float* actions) {
    const Eigen::Index n = obs.cols();
    const Eigen::Index chunk = actor->max_batch();
    for (Eigen::Index c = 0; c < n; c += chunk) {
      const Eigen::Index len = std::min(chunk, n - c);
      auto out = actor->Forward(obs.middleCols(c, len));
      for (Eigen::Index j = 0; j < len; ++j) actions[c + j] = out(0, j);
    }
  };
}

}  // namespace airdrop
