// LearnerLoop: the learner's state and bookkeeping, shared by the in-process
// trainer (learner/local_trainer.h) and the cluster learner
// (learner/learner_app.cc), which feed it finished episodes and sampled
// batches however they receive them. It owns the Ddpg, the episode log
// (metrics.csv), the validation keeper (validation.csv), the counters
// (episodes, env steps, beta, critic loss, resumes, wall time over all
// resumes) and the run folder's artifacts (learner/run_artifacts.h).
//
// Checkpoints: CheckpointDue() turns true every schedule.checkpoint_period_s
// of wall time or every schedule.checkpoint_every_fraction of the episode
// budget, whichever comes first; WriteCheckpoint() then syncs the CSVs and
// writes checkpoint.pb (everything needed to continue: networks, optimisers,
// Rng, counters, keeper) and policy.pb. A run created with resume = true
// continues from the newest usable checkpoint in its folder (falling back to
// checkpoint.pb.prev) with the configuration saved there, truncating the
// CSVs to the checkpoint's episode count: the episodes after it are redone,
// and metrics.csv ends up with one row per episode of the whole run.
//
// Thread-safety: none; one thread drives a LearnerLoop.
#pragma once

#include <google/protobuf/message.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/base/status.h"
#include "common/nn/mlp.h"
#include "common/proto/config.pb.h"
#include "common/proto/model.pb.h"
#include "common/sim/uav_env.h"
#include "learner/ddpg.h"
#include "learner/run_artifacts.h"
#include "learner/training_log.h"

namespace airdrop {

struct LearnerLoopOptions {
  // The run folder; empty: nothing is written and nothing can be resumed.
  std::string out_dir;
  // Continue the run in out_dir instead of starting a new one (which
  // empties the CSVs and removes old checkpoints).
  bool resume = false;
  // The checkpoint's envelope kind: "learner" (cluster) or "trainer"
  // (in-process, whose extra state holds the replay table). A run resumes
  // only from its own kind.
  std::string checkpoint_kind = "learner";
  int window = 100;  // episodes in the moving win rate
  // Validation on its own thread (BestPolicyKeeper::set_async): the cluster
  // learner's updates go on meanwhile. Same results; the in-process trainer
  // keeps it in line (one core).
  bool async_validation = false;
};

struct Progress {
  uint64_t episodes = 0, env_steps = 0, updates = 0;
  double recent_win_rate = 0, critic_loss = 0, wall_seconds = 0;
  double validation_win_rate = -1;
};

// The policy to test and where it comes from ("final" or "best validation
// ..."), as BestPolicyKeeper::ChoosePolicy gives it.
struct ChosenPolicy {
  Mlp policy;
  std::string source;
};

class LearnerLoop {
 public:
  // A new run with `cfg` or, with options.resume, the run saved in
  // options.out_dir (its config.txt; `cfg` is then not used). Fails
  // clearly, writing nothing, if there is no saved configuration or usable
  // checkpoint, or the checkpoint does not fit the configuration (task,
  // network shapes) or the CSVs.
  static StatusOr<std::unique_ptr<LearnerLoop>> Create(const config::RunConfig& cfg,
                                                       const LearnerLoopOptions& options);

  // The run's configuration (the saved one after a resume).
  const config::RunConfig& config() const { return cfg_; }

  // Counts and logs one finished episode, then validates the policy if a
  // validation period ended. Fails once the budget is reached, or with the
  // first CSV write error (the log is buffered: most come from Flush).
  Status AddEpisode(uint32_t actor_index, int steps, Outcome outcome, double total_reward);
  // One DDPG update (Ddpg::Update); `beta` is the batch's importance
  // exponent, logged with the following episodes. On error nothing is
  // counted and the Ddpg's status is returned unchanged.
  Status Train(const TrainingBatch& batch, double beta, std::vector<float>* abs_td,
               UpdateStats* stats);

  uint64_t episodes() const { return episodes_; }
  uint64_t budget() const { return budget_; }
  bool done() const { return episodes_ >= budget_; }
  Ddpg& ddpg() { return *ddpg_; }
  const Ddpg& ddpg() const { return *ddpg_; }
  uint64_t updates() const { return static_cast<uint64_t>(ddpg_->updates()); }
  // Steps of the finished episodes (over all resumes).
  uint64_t env_steps() const { return env_steps_; }
  uint64_t wins() const { return log_.wins(); }
  uint32_t resumes() const { return resumes_; }
  double beta() const { return beta_; }
  double critic_loss() const { return critic_loss_; }
  double recent_win_rate() const { return log_.recent_win_rate(); }
  double train_win_rate() const;
  // The last validation's win rate, -1 before the first.
  double validation_win_rate() const { return keeper_.last_win_rate(); }
  // Training wall time, including the time before earlier resumes.
  double wall_seconds() const;
  Progress progress() const;
  const EpisodeLog& log() const { return log_; }
  const BestPolicyKeeper& keeper() const { return keeper_; }
  const RunArtifacts& artifacts() const { return artifacts_; }

  // After a resume: the checkpoint file used, and the `extra` state that
  // WriteCheckpoint stored (serialised; empty if none or not resumed).
  const std::string& resumed_from() const { return resumed_from_; }
  const std::string& restored_extra() const { return restored_extra_; }

  // True when a periodic checkpoint is due (never without a run folder).
  bool CheckpointDue() const;
  // Syncs metrics.csv and validation.csv, then writes checkpoint.pb (with
  // `extra`, a caller's own state, stored serialised) and policy.pb. A
  // no-op without a run folder. On error (e.g. a full disk) the previous
  // checkpoint stays valid and the Status names the file.
  Status WriteCheckpoint(const google::protobuf::Message* extra = nullptr);
  // The end of training (budget reached or stopped): the final checkpoint,
  // policy.pb and config.txt. Returns the policy to test.
  StatusOr<ChosenPolicy> Finish(const google::protobuf::Message* extra = nullptr);

  // The learner's counts for learner.json (caller adds its own and
  // policy_source) and for report.json (caller adds eval, transitions and
  // policy_source).
  void FillProcessSummary(model::ProcessSummary* summary) const;
  RunSummary MakeRunSummary() const;

 private:
  using Clock = std::chrono::steady_clock;
  LearnerLoop(const config::RunConfig& cfg, const LearnerLoopOptions& options);
  Status StartFresh();
  Status Resume();
  model::CheckpointProto MakeCheckpoint(const google::protobuf::Message* extra) const;
  void ScheduleNextCheckpoint();

  config::RunConfig cfg_;
  LearnerLoopOptions options_;
  RunArtifacts artifacts_;
  std::unique_ptr<Ddpg> ddpg_;
  EpisodeLog log_;
  BestPolicyKeeper keeper_;
  uint64_t budget_ = 0;
  uint64_t episodes_ = 0;
  uint64_t env_steps_ = 0;
  uint32_t resumes_ = 0;
  double beta_ = 0;
  double critic_loss_ = 0;
  double wall_before_ = 0;  // wall seconds of the run before this process
  Clock::time_point start_;
  std::string resumed_from_;
  std::string restored_extra_;
  // Checkpoint schedule.
  uint64_t checkpoint_episode_step_ = 0;  // 0: no episode trigger
  uint64_t next_checkpoint_episode_ = 0;
  Clock::duration checkpoint_period_{};  // zero: no time trigger
  Clock::time_point last_checkpoint_;
};

}  // namespace airdrop
