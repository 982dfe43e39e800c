// Rollout: steps a vector of UAV environments with the current actor network
// plus per-environment OU noise (Eq. 33-34), collects transitions and
// finished-episode records, and restarts finished episodes. The same code
// drives the in-process trainer (learner/local_trainer.h) and the
// airdrop-actor process (actor/actor_app.h).
//
// Training episodes of actor `actor_index` draw their initial conditions from
// the stream (seed, actor_index << 40 | n), n = that actor's episode count, so
// actors never fly the same episode and training never touches the
// evaluation (EvalConfig.seed) or validation streams.
// Thread-safety: none; one thread owns a RolloutWorker.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/nn/mlp.h"
#include "common/proto/config.pb.h"
#include "common/rl/ou_noise.h"
#include "common/sim/uav_env.h"

namespace airdrop {

// Transitions in the wire/replay layout: row-major states.
struct TransitionBuffer {
  int state_dim = 0;
  std::vector<float> states, actions, rewards, next_states;
  std::vector<uint8_t> terminals;

  size_t size() const { return rewards.size(); }
  void clear() {
    states.clear();
    actions.clear();
    rewards.clear();
    next_states.clear();
    terminals.clear();
  }
  // Drops the first n transitions (n <= size()).
  void EraseFront(size_t n) {
    const size_t dim = static_cast<size_t>(state_dim);
    states.erase(states.begin(), states.begin() + static_cast<ptrdiff_t>(n * dim));
    next_states.erase(next_states.begin(), next_states.begin() + static_cast<ptrdiff_t>(n * dim));
    actions.erase(actions.begin(), actions.begin() + static_cast<ptrdiff_t>(n));
    rewards.erase(rewards.begin(), rewards.begin() + static_cast<ptrdiff_t>(n));
    terminals.erase(terminals.begin(), terminals.begin() + static_cast<ptrdiff_t>(n));
  }
};

struct EpisodeRecord {
  uint64_t actor_episode = 0;  // per-actor counter
  int steps = 0;
  Outcome outcome = Outcome::kNone;
  double total_reward = 0;
};

// The OU noise of the run `cfg` describes (noise.*), its sigma multiplied by
// `sigma_scale` (an actor's --noise-scale).
OuOptions NoiseOptionsFromConfig(const config::RunConfig& cfg, double sigma_scale = 1.0);

class RolloutWorker {
 public:
  RolloutWorker(const EnvParams& params, int num_envs, const OuOptions& noise, uint64_t seed,
                uint64_t actor_index, Mlp policy);

  // One environment step in every environment: appends the transitions that
  // ended to `out` (num_envs of them without action repeat) and one record
  // per finished episode to `finished`. With params.action_repeat = k an
  // environment decides (policy plus one noise sample) at its episode's
  // steps 0, k, 2k, ..., holds that action in between, and its transition
  // ends after k steps or with the episode: (s at the decision, a,
  // sum_i gamma^i r_i, the state after, terminal).
  void Step(TransitionBuffer* out, std::vector<EpisodeRecord>* finished);

  Mlp& policy() { return policy_; }
  uint64_t env_steps() const { return env_steps_; }
  uint64_t episodes_started() const { return next_episode_; }
  int num_envs() const { return env_.num_envs(); }
  int obs_dim() const { return env_.obs_dim(); }
  void set_noise_sigma(double sigma) { noise_.set_sigma(sigma); }

 private:
  void StartEpisode(int slot);

  VecEnv env_;
  OuNoise noise_;
  Mlp policy_;
  uint64_t seed_;
  uint64_t actor_index_;
  uint64_t next_episode_ = 0;
  uint64_t env_steps_ = 0;
  std::vector<uint64_t> slot_episode_;
  std::vector<double> slot_reward_;
  std::vector<float> obs_, actions_;
  // Action repeat: per slot, the observation at its last decision and the
  // discounted reward since then; gamma^j for the block's j-th step.
  EnvParams params_;
  std::vector<float> decision_obs_;
  std::vector<double> block_reward_, block_discount_by_step_;
  StepOutput step_;
};

}  // namespace airdrop
