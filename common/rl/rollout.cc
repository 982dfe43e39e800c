#include "common/rl/rollout.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "common/sim/tasks.h"

namespace airdrop {

OuOptions NoiseOptionsFromConfig(const config::RunConfig& cfg, double sigma_scale) {
  const auto& n = cfg.noise();
  return OuOptions{n.kappa(), n.mu(), n.sigma() * sigma_scale, n.dt()};
}

RolloutWorker::RolloutWorker(const EnvParams& params, int num_envs, const OuOptions& noise,
                             uint64_t seed, uint64_t actor_index, Mlp policy)
    : env_(params, num_envs),
      noise_(noise, num_envs, DeriveSeed(seed, 0x0E0E0000ULL + actor_index)),
      policy_(std::move(policy)),
      seed_(seed),
      actor_index_(actor_index),
      slot_episode_(static_cast<size_t>(num_envs)),
      slot_reward_(static_cast<size_t>(num_envs)),
      obs_(static_cast<size_t>(num_envs) * static_cast<size_t>(ObservationSize(params))),
      actions_(static_cast<size_t>(num_envs)),
      params_(params),
      decision_obs_(obs_.size()),
      block_reward_(static_cast<size_t>(num_envs), 0.0) {
  for (int j = 0; j < std::max(1, params.action_repeat); ++j) {
    block_discount_by_step_.push_back(std::pow(params.gamma, j));
  }
  AIRDROP_CHECK(policy_.input_dim() == ObservationSize(params));
  for (int i = 0; i < num_envs; ++i) StartEpisode(i);
}

void RolloutWorker::StartEpisode(int slot) {
  const uint64_t episode = next_episode_++;
  env_.Reset(slot, seed_, (actor_index_ << 40) | episode);
  noise_.Reset(slot);
  slot_episode_[static_cast<size_t>(slot)] = episode;
  slot_reward_[static_cast<size_t>(slot)] = 0.0;
}

void RolloutWorker::Step(TransitionBuffer* out, std::vector<EpisodeRecord>* finished) {
  const int n = env_.num_envs();
  const int dim = env_.obs_dim();
  const size_t sdim = static_cast<size_t>(dim);
  out->state_dim = dim;
  env_.Observe(obs_.data());
  // The policy runs in chunks of its buffer size; a slot between its
  // decisions keeps its action (and draws no noise).
  const ConstMatrixMap obs(obs_.data(), dim, n);
  for (int c = 0; c < n; c += policy_.max_batch()) {
    const int len = std::min(policy_.max_batch(), n - c);
    auto mu = policy_.Forward(obs.middleCols(c, len));
    for (int j = 0; j < len; ++j) {
      const int i = c + j;
      if (!IsDecisionStep(env_.state(i), params_)) continue;
      const double a = static_cast<double>(mu(0, j)) + noise_.Sample(i);
      actions_[static_cast<size_t>(i)] = static_cast<float>(std::clamp(a, -1.0, 1.0));
    }
  }
  const bool repeat = params_.action_repeat > 1;
  if (repeat) {
    for (int i = 0; i < n; ++i) {
      if (!IsDecisionStep(env_.state(i), params_)) continue;
      const size_t si = static_cast<size_t>(i);
      std::copy_n(obs_.begin() + static_cast<ptrdiff_t>(si * sdim), sdim,
                  decision_obs_.begin() + static_cast<ptrdiff_t>(si * sdim));
      block_reward_[si] = 0.0;
    }
  }
  env_.Step(actions_.data(), &step_);
  env_steps_ += static_cast<uint64_t>(n);
  if (!repeat) {
    out->states.insert(out->states.end(), obs_.begin(), obs_.end());
    out->actions.insert(out->actions.end(), actions_.begin(), actions_.end());
    out->rewards.insert(out->rewards.end(), step_.reward.begin(), step_.reward.end());
    out->next_states.insert(out->next_states.end(), step_.next_obs.begin(), step_.next_obs.end());
    out->terminals.insert(out->terminals.end(), step_.terminal.begin(), step_.terminal.end());
  } else {
    for (int i = 0; i < n; ++i) {
      const size_t si = static_cast<size_t>(i);
      // env_.state(i).steps counts this step (the slot restarts below).
      const int in_block = (env_.state(i).steps - 1) % params_.action_repeat;
      block_reward_[si] += block_discount_by_step_[static_cast<size_t>(in_block)] *
                           static_cast<double>(step_.reward[si]);
      if (!step_.done[si] && !IsDecisionStep(env_.state(i), params_)) continue;
      const auto from = decision_obs_.begin() + static_cast<ptrdiff_t>(si * sdim);
      out->states.insert(out->states.end(), from, from + static_cast<ptrdiff_t>(sdim));
      out->actions.push_back(actions_[si]);
      out->rewards.push_back(static_cast<float>(block_reward_[si]));
      const auto next = step_.next_obs.begin() + static_cast<ptrdiff_t>(si * sdim);
      out->next_states.insert(out->next_states.end(), next, next + static_cast<ptrdiff_t>(sdim));
      out->terminals.push_back(step_.terminal[si]);
    }
  }
  for (int i = 0; i < n; ++i) {
    const size_t si = static_cast<size_t>(i);
    slot_reward_[si] += step_.reward[si];
    if (step_.done[si]) {
      finished->push_back(
          {slot_episode_[si], env_.state(i).steps, step_.outcome[si], slot_reward_[si]});
      StartEpisode(i);
    }
  }
}

}  // namespace airdrop
