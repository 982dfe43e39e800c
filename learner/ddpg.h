// The DDPG update of the paper (Algorithm 1, Eqs. 21-32) on Eigen MLPs:
// the critic descends the importance-weighted squared TD error, the actor
// ascends Q(s, mu(s)) through the critic's action gradient (Eq. 26), and the
// targets follow by soft update (Eq. 32). Optional TD3 pieces (twin critics,
// target-policy smoothing, delayed actor updates), gradient clipping and
// reward scaling are off by default, which is the faithful PER-DDPG.
//
// Knows nothing of replay or transport: Update takes a batch view and
// returns the new |TD errors| for the priorities.
// Thread-safety: none; one thread owns a Ddpg.
#pragma once

#include <cstdint>
#include <vector>

#include "common/base/random.h"
#include "common/base/status.h"
#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "common/proto/config.pb.h"
#include "common/proto/model.pb.h"

namespace airdrop {

// A batch in the replay's row-major layout: states[count * state_dim] etc.
struct TrainingBatch {
  int count = 0;
  int state_dim = 0;
  const float* states = nullptr;
  const float* actions = nullptr;  // count (action_dim 1)
  const float* rewards = nullptr;
  const float* next_states = nullptr;
  const uint8_t* terminals = nullptr;
  const float* weights = nullptr;  // importance weights; nullptr = all 1
};

struct DdpgOptions {
  int state_dim = 2;
  std::vector<int> actor_hidden{32, 64};
  std::vector<int> critic_hidden{32, 64};
  int max_batch = 64;
  float actor_lr = 1e-4f;
  float critic_lr = 1e-3f;
  float gamma = 0.99f;
  float tau = 0.005f;
  float adam_beta1 = 0.9f, adam_beta2 = 0.999f, adam_eps = 1e-8f;
  bool twin_critics = false;
  int policy_delay = 1;
  float target_noise = 0.0f;
  float target_noise_clip = 0.5f;
  float grad_clip_norm = 0.0f;
  float reward_scale = 1.0f;
  float policy_smoothness = 0.0f;  // CAPS-style temporal term; 0 = off
  uint64_t init_seed = 1;

  static DdpgOptions FromConfig(const config::RunConfig& cfg);
};

struct UpdateStats {
  double critic_loss = 0;      // mean w * td^2 (Eq. 21 with IS weights)
  double mean_q = 0;           // mean Q(s, a) over the batch
  double actor_objective = 0;  // mean Q(s, mu(s)) when the actor stepped
  bool actor_updated = false;
};

// An Rng's exact state in a checkpoint, and back (fails on a malformed one,
// leaving *rng unchanged).
model::RngProto RngToProto(const Rng& rng);
Status RngFromProto(const model::RngProto& proto, Rng* rng);

class Ddpg {
 public:
  explicit Ddpg(const DdpgOptions& options);

  // One learner step on `batch`. Writes |delta_j| into abs_td (size count)
  // for the priority update (Eq. 28 adds eps in the replay). Fails, without
  // touching the networks, if the batch is malformed or holds a non-finite
  // value; also fails (and restores nothing: the caller should reload a
  // checkpoint) if the update itself produced non-finite parameters.
  Status Update(const TrainingBatch& batch, std::vector<float>* abs_td, UpdateStats* stats);

  // Deterministic action for one state (no noise).
  float Act(const float* state);

  Mlp& actor() { return actor_; }
  const Mlp& actor() const { return actor_; }
  const Mlp& critic() const { return critic_; }
  Mlp& mutable_critic() { return critic_; }
  const Mlp& target_actor() const { return target_actor_; }
  const Mlp& target_critic() const { return target_critic_; }
  int64_t updates() const { return updates_; }
  const DdpgOptions& options() const { return options_; }

  const Adam& actor_optimizer() const { return actor_opt_; }
  const Adam& critic_optimizer() const { return critic_opt_; }

  // Everything an uninterrupted run carries on with: every network and
  // target, every optimiser's moments and step count, the update count and
  // the Rng of the target-policy noise. policy.actor is the online actor.
  model::CheckpointProto ToCheckpoint() const;
  // Restores a checkpoint written by a Ddpg with the same options; continued
  // Update calls then give bit-identical parameters to the run that wrote
  // it. Fails, changing nothing, if a part is missing, a network or
  // optimiser has another shape than these options give, or the twin critic
  // is in one and not the other; the message names the part.
  Status LoadCheckpoint(const model::CheckpointProto& checkpoint);

 private:
  Status ValidateBatch(const TrainingBatch& batch) const;
  void ClipAndStep(Mlp* net, Adam* optimiser) const;
  // Forward of a critic on critic_input_ and the TD step on it; returns loss.
  double TrainCritic(Mlp* critic, Adam* optimiser, const TrainingBatch& batch,
                     std::vector<float>* abs_td, double* mean_q);

  DdpgOptions options_;
  Rng rng_;
  Mlp actor_, critic_, critic2_;
  Mlp target_actor_, target_critic_, target_critic2_;
  Adam actor_opt_, critic_opt_, critic2_opt_;
  int64_t updates_ = 0;
  // Scratch, sized once for max_batch.
  Matrix critic_input_;        // (state_dim + 1) x max_batch
  Matrix target_input_;        // (state_dim + 1) x max_batch
  Matrix grad_q_;              // 1 x max_batch
  Vector targets_;             // max_batch
  Vector next_policy_action_;  // max_batch: mu(s') for the smoothness term
};

}  // namespace airdrop
