#include "common/rollout.h"

#include <algorithm>
#include <utility>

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
      obs_(static_cast<size_t>(num_envs) * static_cast<size_t>(params.obs_dim())),
      actions_(static_cast<size_t>(num_envs)) {
  AIRDROP_CHECK(policy_.input_dim() == params.obs_dim());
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
  out->state_dim = dim;
  env_.Observe(obs_.data());
  // The policy runs in chunks of its buffer size.
  const ConstMatrixMap obs(obs_.data(), dim, n);
  for (int c = 0; c < n; c += policy_.max_batch()) {
    const int len = std::min(policy_.max_batch(), n - c);
    auto mu = policy_.Forward(obs.middleCols(c, len));
    for (int j = 0; j < len; ++j) {
      const double a = static_cast<double>(mu(0, j)) + noise_.Sample(c + j);
      actions_[static_cast<size_t>(c) + static_cast<size_t>(j)] =
          static_cast<float>(std::clamp(a, -1.0, 1.0));
    }
  }
  env_.Step(actions_.data(), &step_);
  env_steps_ += static_cast<uint64_t>(n);
  out->states.insert(out->states.end(), obs_.begin(), obs_.end());
  out->actions.insert(out->actions.end(), actions_.begin(), actions_.end());
  out->rewards.insert(out->rewards.end(), step_.reward.begin(), step_.reward.end());
  out->next_states.insert(out->next_states.end(), step_.next_obs.begin(), step_.next_obs.end());
  out->terminals.insert(out->terminals.end(), step_.terminal.begin(), step_.terminal.end());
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
