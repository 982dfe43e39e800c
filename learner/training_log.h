// Bookkeeping shared by the in-process trainer and the distributed learner:
// the per-episode metrics CSV, a moving win rate, periodic validation that
// keeps the best policy, and the run report (report.json).
// Thread-safety: none; owned by the learner's main loop.
#pragma once

#include <cstdint>
#include <deque>
#include <fstream>
#include <optional>
#include <string>

#include "common/evaluation.h"
#include "common/mlp.h"
#include "common/proto/config.pb.h"
#include "common/status.h"
#include "common/uav_env.h"

namespace airdrop {

struct EpisodeRow {
  uint64_t episode = 0;      // global index over all actors
  uint32_t actor = 0;
  int steps = 0;
  Outcome outcome = Outcome::kNone;
  double total_reward = 0;
};

class EpisodeLog {
 public:
  // Writes CSV to `path` if non-empty. Window: episodes in the moving rate.
  static StatusOr<EpisodeLog> Open(const std::string& path, int window = 100);

  // Appends one episode with the learner's state at that time.
  void Add(const EpisodeRow& row, uint64_t env_steps, uint64_t updates, double critic_loss,
           double beta, double wall_seconds);
  double recent_win_rate() const;
  double recent_mean_reward() const;
  uint64_t episodes() const { return episodes_; }
  uint64_t wins() const { return wins_; }
  void Flush();

 private:
  std::unique_ptr<std::ofstream> file_;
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
  BestPolicyKeeper(const config::RunConfig& cfg, const std::string& csv_path);
  bool enabled() const { return every_ > 0; }
  // Call after each finished episode; validates when a period boundary passes.
  // Returns true if it ran a validation.
  bool MaybeValidate(uint64_t episodes_done, Mlp* policy, uint64_t updates, double wall_seconds);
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
  std::unique_ptr<std::ofstream> csv_;
};

struct TransitionCounts {
  uint64_t sent = 0, received = 0, dropped = 0;
};

struct RunSummary {
  std::string replay;  // "per" or "uniform"
  int actors = 1;
  uint64_t episodes = 0;
  uint64_t env_steps = 0;
  uint64_t learner_updates = 0;
  double wall_seconds = 0;
  double train_win_rate = 0;  // over all training episodes (with noise)
  EvalResult eval;
  std::string policy_source;  // "final" or "best validation ..."
  TransitionCounts transitions;
  std::string extra_json;     // appended fields, e.g. "\"dropped_by_reason\": {...}"
};

std::string ReportJson(const config::RunConfig& cfg, const RunSummary& summary);
Status WriteTextFile(const std::string& path, const std::string& text);
Status WriteBinaryProto(const std::string& path, const google::protobuf::Message& message);
Status ReadBinaryProto(const std::string& path, google::protobuf::Message* message);

}  // namespace airdrop
