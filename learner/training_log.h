// Bookkeeping shared by the in-process trainer and the distributed learner:
// the per-episode metrics CSV, a moving win rate, and periodic validation
// that keeps the best policy. The run's report is learner/run_artifacts.h's.
//
// Both CSV writers are checked (common/base/file_io.h AppendFile): rows are
// buffered, a failed write never leaves a partial row, and the error comes
// back from Flush / Sync / status(). Both can resume a run from a
// checkpoint: the rows after the checkpoint are dropped (they are redone).
//
// Thread-safety: none; owned by the learner's main loop.
#pragma once

#include <cstdint>
#include <deque>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/base/file_io.h"
#include "common/base/status.h"
#include "common/nn/mlp.h"
#include "common/proto/config.pb.h"
#include "common/proto/model.pb.h"
#include "common/rl/evaluation.h"
#include "common/sim/uav_env.h"

namespace airdrop {

struct EpisodeRow {
  uint64_t episode = 0;  // global index over all actors
  uint32_t actor = 0;
  int steps = 0;
  Outcome outcome = Outcome::kNone;
  double total_reward = 0;
};

class EpisodeLog {
 public:
  static constexpr const char* kHeader =
      "episode,actor,steps,outcome,win,total_reward,env_steps,updates,critic_loss,"
      "beta,win_rate_recent,reward_recent,wall_seconds\n";

  // A new log, writing CSV to `path` (created or emptied) if non-empty.
  // Window: episodes in the moving rate.
  static StatusOr<EpisodeLog> Open(const std::string& path, int window = 100);
  // Continues the log in `path` after its rows for episodes 0..episodes-1,
  // truncating any later rows, with the counters and the moving window
  // rebuilt from the kept rows. Fails, changing nothing, if the file is
  // missing, its header differs or it lacks one of those rows.
  static StatusOr<EpisodeLog> Resume(const std::string& path, uint64_t episodes, int window = 100);

  // Appends one episode with the learner's state at that time. Buffered: a
  // write error is kept in status() and returned by the next Flush.
  void Add(const EpisodeRow& row, uint64_t env_steps, uint64_t updates, double critic_loss,
           double beta, double wall_seconds);
  double recent_win_rate() const;
  double recent_mean_reward() const;
  uint64_t episodes() const { return episodes_; }
  uint64_t wins() const { return wins_; }
  // Writes the buffered rows (Sync: and fsyncs). Ok once all are written.
  Status Flush();
  Status Sync();
  // The error of the last write Add triggered, if it failed since.
  const Status& status() const { return write_status_; }

 private:
  void Count(bool win, double total_reward);

  AppendFile file_;
  Status write_status_;
  int window_ = 100;
  std::deque<uint8_t> recent_;
  std::deque<double> recent_rewards_;
  double recent_reward_sum_ = 0;
  int recent_wins_ = 0;
  uint64_t episodes_ = 0, wins_ = 0;
};

// Evaluates the policy every `every` episodes on the validation seeds
// (never the test seeds) and keeps a copy of the best one.
class BestPolicyKeeper {
 public:
  static constexpr const char* kHeader = "episode,updates,win_rate,best_win_rate,wall_seconds\n";

  // A new keeper; creates (or empties) `csv_path` if non-empty and
  // validation is on. An error opening it is kept in status().
  BestPolicyKeeper(const config::RunConfig& cfg, const std::string& csv_path);
  // A keeper continuing from `state` (ToProto of one with the same
  // configuration) after `episodes_done` episodes: the CSV keeps its rows
  // for episodes <= episodes_done and drops the rest. `actor` gives the
  // shape a kept best policy must have. Fails, changing no file, on a
  // malformed state, a best policy of another shape, or a missing CSV.
  static StatusOr<BestPolicyKeeper> Resume(const config::RunConfig& cfg,
                                           const std::string& csv_path,
                                           const model::KeeperStateProto& state,
                                           uint64_t episodes_done, const Mlp& actor);

  bool enabled() const { return every_ > 0; }
  // Call after each finished episode; validates when a period boundary passes.
  // Returns true if it ran (or, async, started) a validation.
  bool MaybeValidate(uint64_t episodes_done, Mlp* policy, uint64_t updates, double wall_seconds);
  // Async: a validation evaluates a copy of the policy on its own thread
  // while training goes on (the cluster learner: off its critical path).
  // The results are the same as in order; they are recorded at the next
  // MaybeValidate after they are ready, or by Settle().
  void set_async(bool async) { async_ = async; }
  // Waits for a validation in progress and records it. Call before reading
  // the results (best, rates, ToProto) for a checkpoint or the end.
  void Settle();
  // The best policy seen, if schedule.keep_best_policy (else nullopt).
  const std::optional<Mlp>& best() const { return best_; }
  // The policy to test: the best validated one if kept, else `last`; sets
  // *source to "final" or "best validation <rate> at episode <n>".
  Mlp ChoosePolicy(const Mlp& last, std::string* source) const;
  // Wall time at which validation first reached `rate` (-1: never).
  double first_time_at_or_above(double rate) const;
  double best_win_rate() const { return best_win_rate_; }
  uint64_t best_episode() const { return best_episode_; }
  double last_win_rate() const { return last_win_rate_; }
  uint64_t next_validation_episode() const { return next_; }

  // Everything Resume needs: best policy, rates, episodes and history.
  model::KeeperStateProto ToProto() const;
  // Ok, or the first CSV error since the last successful Flush.
  const Status& status() const { return csv_status_; }
  Status Flush();
  Status Sync();

 private:
  EnvParams params_;
  EvalOptions options_;
  uint64_t every_ = 0;
  uint64_t next_ = 0;
  std::optional<Mlp> best_;
  double best_win_rate_ = -1.0;
  double last_win_rate_ = -1.0;
  uint64_t best_episode_ = 0;
  bool keep_best_ = false;
  std::vector<std::pair<double, double>> history_;  // (wall seconds, win rate)
  bool async_ = false;
  std::future<EvalResult> pending_;  // an async validation in progress
  std::shared_ptr<const Mlp> pending_policy_;
  uint64_t pending_episode_ = 0, pending_updates_ = 0;
  double pending_wall_ = 0;
  void Record(const EvalResult& r, uint64_t episodes_done, uint64_t updates, double wall_seconds,
              const Mlp& policy);
  AppendFile csv_;
  Status csv_status_;
};

}  // namespace airdrop
