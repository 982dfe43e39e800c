// The files of a run folder, written in one place for the in-process trainer
// and the cluster learner: config.txt (the resolved configuration, read back
// by a resume), checkpoint.pb (+ checkpoint.pb.prev, common/runtime/checkpoint_file.h),
// policy.pb (read by airdrop-eval and airdrop-actor), report.json and
// <process>.json. The CSV logs live beside them (learner/training_log.h).
// Every whole-file write is atomic: a file is either its old or its new
// version, never empty or cut short.
//
// Thread-safety: const methods on distinct paths may run concurrently; a
// folder is written by one process.
#pragma once

#include <string>
#include <string_view>

#include "common/base/status.h"
#include "common/nn/mlp.h"
#include "common/proto/config.pb.h"
#include "common/proto/model.pb.h"
#include "learner/training_log.h"

namespace airdrop {

inline constexpr const char* kConfigFile = "config.txt";
inline constexpr const char* kCheckpointFile = "checkpoint.pb";
inline constexpr const char* kPolicyFile = "policy.pb";
inline constexpr const char* kMetricsFile = "metrics.csv";
inline constexpr const char* kValidationFile = "validation.csv";
inline constexpr const char* kReportFile = "report.json";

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
  // `name` is e.g. "learner.json" (common/runtime/process_summary.h format).
  Status WriteProcessSummary(std::string_view name, const model::ProcessSummary& summary) const;

 private:
  std::string dir_;
};

}  // namespace airdrop
