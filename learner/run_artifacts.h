// The files of a run folder, written in one place for the in-process trainer
// and the cluster learner: config.txt (the resolved configuration, read back
// by a resume), checkpoint.pb (+ checkpoint.pb.prev, common/runtime/checkpoint_file.h),
// policy.pb (read by airdrop-eval and airdrop-actor), report.json and
// <process>.json. The CSV logs live beside them (learner/training_log.h).
//
// report.json has one writer, WriteReport, for both kinds of run: an
// in-process run's summary comes from its trainer, a cluster run's from the
// exit summaries of all its processes (WriteClusterReport adds them up).
// Every whole-file write is atomic: a file is either its old or its new
// version, never empty or cut short.
//
// Thread-safety: const methods on distinct paths may run concurrently; a
// folder is written by one process.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/base/status.h"
#include "common/nn/mlp.h"
#include "common/proto/config.pb.h"
#include "common/proto/model.pb.h"
#include "common/rl/evaluation.h"

namespace airdrop {

inline constexpr const char* kConfigFile = "config.txt";
inline constexpr const char* kCheckpointFile = "checkpoint.pb";
inline constexpr const char* kPolicyFile = "policy.pb";
inline constexpr const char* kMetricsFile = "metrics.csv";
inline constexpr const char* kValidationFile = "validation.csv";
inline constexpr const char* kReportFile = "report.json";

struct TransitionCounts {
  uint64_t sent = 0, received = 0, dropped = 0;
};

// What a cluster run's report adds to an in-process run's: the exit
// summaries of every incarnation of every process, added up.
struct ClusterAccounting {
  std::map<std::string, uint64_t> dropped_by_reason;
  bool transitions_accounted = false;  // sent == received + dropped
  uint64_t actor_incarnations = 0;     // including the killed ones
  uint64_t killed_actor_incarnations = 0;
  uint64_t transitions_unaccounted = 0;
  uint64_t replay_resumes = 0;
  std::vector<std::pair<std::string, uint64_t>> restarts;  // by process, as supervised
  // By "<role>: <topic>: <reason>"; totals are the sums.
  std::map<std::string, uint64_t> ignored_by_reason, rejected_by_reason;
  std::map<std::string, double> cpu_seconds;  // user + system, by role
  double learner_update_seconds = 0;
  double learner_utilisation = 0;  // update seconds over the learner's own wall time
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
  uint32_t resumes = 0;                      // times the run was resumed from a checkpoint
  std::optional<ClusterAccounting> cluster;  // a cluster run's
};

// What the cluster's supervisor knows that no process summary holds.
struct ClusterRun {
  double wall_seconds = -1;  // >= 0: replaces the learner's wall time in the report
  std::vector<std::pair<std::string, uint64_t>> restarts;
};

// report.json's text.
std::string ReportJson(const config::RunConfig& cfg, const RunSummary& summary);

// The policy file written beside a run and read by airdrop-eval.
model::PolicyProto MakePolicyProto(const config::RunConfig& cfg, const Mlp& actor, uint64_t version,
                                   const std::string& note);

class RunArtifacts {
 public:
  // `dir` empty: a run that writes nothing (every Write is a no-op).
  explicit RunArtifacts(std::string dir) : dir_(std::move(dir)) {}

  bool enabled() const { return !dir_.empty(); }
  const std::string& dir() const { return dir_; }
  // dir/name, or "" when disabled.
  std::string Path(std::string_view name) const;

  // Creates the folder (and its parents) if missing.
  Status CreateFolder() const;
  // Removes checkpoint.pb and checkpoint.pb.prev: a fresh run in an old
  // folder must never be resumed from the old run's checkpoint.
  Status RemoveCheckpoints() const;

  Status WriteConfig(const config::RunConfig& cfg) const;
  // The configuration a run saved in `dir` (config.txt), resolved and
  // validated; fails naming the file if there is none.
  static StatusOr<config::RunConfig> ReadConfig(const std::string& dir);

  Status WritePolicy(const model::PolicyProto& policy) const;
  // checkpoint.pb through the envelope, the previous one kept as .prev.
  Status WriteCheckpoint(std::string_view kind, const model::CheckpointProto& checkpoint) const;
  // The newest usable checkpoint (checkpoint.pb, else .prev); returns the
  // file read.
  StatusOr<std::string> ReadCheckpoint(std::string_view kind,
                                       model::CheckpointProto* checkpoint) const;

  Status WriteReport(const config::RunConfig& cfg, const RunSummary& summary) const;
  // A cluster run's report.json: the exit summaries in the folder (every
  // <process>.json) added up, with the Monte-Carlo test `eval` of the
  // policy `policy_source`. Transition accounting: sent (every actor
  // incarnation) == received + dropped (the replay's counts). An actor
  // incarnation that was killed wrote no summary: what it sent is what the
  // replay saw of its stream. Transitions an actor sent that the replay's
  // final incarnation never saw (sent to a replay that crashed after its
  // last checkpoint, with nothing later from that stream to reveal the gap)
  // are counted as dropped when the replay was restarted, or when the actor
  // left to rejoin after a pause longer than the DDS lease (DDS drops a
  // writer's unacknowledged samples then); otherwise they stay unaccounted
  // and transitions_accounted is false. Fails naming a summary it cannot read.
  Status WriteClusterReport(const config::RunConfig& cfg, const EvalResult& eval,
                            const std::string& policy_source, const ClusterRun& run) const;
  // `name` is e.g. "learner.json" (common/runtime/process_summary.h format).
  Status WriteProcessSummary(std::string_view name, const model::ProcessSummary& summary) const;

 private:
  std::string dir_;
};

}  // namespace airdrop
