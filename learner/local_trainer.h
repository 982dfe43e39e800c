// The whole PER-DDPG loop of Algorithm 1 in one process: a RolloutWorker
// feeds a ReplayTable, and every K environment steps (counted over all
// environments) one DDPG update runs on a batch of k sampled transitions, whose
// priorities are then updated. This is the reference the distributed cluster
// is compared against, and the engine of `airdrop-train`.
// Thread-safety: none; Run() blocks the calling thread.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "actor/rollout.h"
#include "common/proto/config.pb.h"
#include "learner/ddpg.h"
#include "learner/training_log.h"
#include "replay/replay_table.h"

namespace airdrop {

struct Progress {
  uint64_t episodes = 0, env_steps = 0, updates = 0;
  double recent_win_rate = 0, critic_loss = 0, wall_seconds = 0;
  double validation_win_rate = -1;
};

class LocalTrainer {
 public:
  // `out_dir` empty: nothing is written to disk.
  static StatusOr<std::unique_ptr<LocalTrainer>> Create(const config::RunConfig& cfg,
                                                        const std::string& out_dir);

  // Trains to the episode budget (or until *stop), evaluates the chosen
  // policy on the test seeds and, with an output folder, writes
  // metrics.csv, validation.csv, checkpoint.pb, policy.pb and report.json.
  StatusOr<RunSummary> Run(const std::function<void(const Progress&)>& on_progress,
                           const std::atomic<bool>* stop = nullptr);

  Ddpg& agent() { return *ddpg_; }

 private:
  LocalTrainer(const config::RunConfig& cfg, std::string out_dir);

  config::RunConfig cfg_;
  std::string out_dir_;
  std::unique_ptr<Ddpg> ddpg_;
  std::unique_ptr<replay::ReplayTable> table_;
  std::unique_ptr<RolloutWorker> worker_;
};

// The policy file written beside a run and read by airdrop-eval.
model::PolicyProto MakePolicyProto(const config::RunConfig& cfg, const Mlp& actor,
                                   uint64_t version, const std::string& note);

}  // namespace airdrop
