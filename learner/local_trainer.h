// The whole PER-DDPG loop of Algorithm 1 in one process: a RolloutWorker
// feeds a ReplayTable, and every K environment steps (counted over all
// environments) one DDPG update runs on a batch of k sampled transitions, whose
// priorities are then updated. This is the reference the distributed cluster
// is compared against, and the engine of `airdrop-train`. The learner's state,
// logs, checkpoints and artifacts are a LearnerLoop's (learner/learner_loop.h).
//
// Checkpoints (of kind "trainer") add the replay table, the sampling Rng and
// the update schedule to the learner's state. A resumed run does not restore
// the rollout worker's environments and OU noise: it starts new episodes on
// the stream of actor index = resumes (common/rl/rollout.h), so no episode is
// flown twice; the episodes in flight at the checkpoint are lost.
// Thread-safety: none; Run() blocks the calling thread.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "common/proto/config.pb.h"
#include "common/proto/model.pb.h"
#include "common/rl/rollout.h"
#include "learner/ddpg.h"
#include "learner/learner_loop.h"
#include "learner/run_artifacts.h"
#include "learner/training_log.h"
#include "replay/replay_table.h"

namespace airdrop {

class LocalTrainer {
 public:
  // `out_dir` empty: nothing is written to disk. With `resume`, continues
  // the run saved in `out_dir` (with its saved configuration, not `cfg`)
  // from its newest usable checkpoint.
  static StatusOr<std::unique_ptr<LocalTrainer>> Create(const config::RunConfig& cfg,
                                                        const std::string& out_dir,
                                                        bool resume = false);

  // Trains to the episode budget (or until *stop), evaluates the chosen
  // policy on the test seeds and, with an output folder, writes
  // metrics.csv, validation.csv, checkpoint.pb (also periodically),
  // policy.pb, config.txt and report.json. Fails on the first error,
  // e.g. a write to a full disk, naming the file.
  StatusOr<RunSummary> Run(const std::function<void(const Progress&)>& on_progress,
                           const std::atomic<bool>* stop = nullptr);

  Ddpg& agent() { return loop_->ddpg(); }
  const LearnerLoop& loop() const { return *loop_; }
  const config::RunConfig& config() const { return loop_->config(); }

 private:
  LocalTrainer() = default;
  model::TrainerStateProto TrainerState() const;
  Status RestoreTrainerState(const std::string& bytes);

  std::unique_ptr<LearnerLoop> loop_;
  std::unique_ptr<replay::ReplayTable> table_;
  std::unique_ptr<RolloutWorker> worker_;
  Rng sample_rng_;
  uint64_t steps_since_update_ = 0;
};

}  // namespace airdrop
