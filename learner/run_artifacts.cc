#include "learner/run_artifacts.h"

#include <filesystem>
#include <system_error>

#include "common/base/file_io.h"
#include "common/config/config.h"
#include "common/runtime/checkpoint_file.h"
#include "common/runtime/process_summary.h"

namespace airdrop {

model::PolicyProto MakePolicyProto(const config::RunConfig& cfg, const Mlp& actor, uint64_t version,
                                   const std::string& note) {
  model::PolicyProto p;
  p.set_task(cfg.task());
  p.set_version(version);
  *p.mutable_actor() = actor.ToProto();
  p.set_config_text(config::ToText(cfg));
  p.set_note(note);
  return p;
}

std::string RunArtifacts::Path(std::string_view name) const {
  return enabled() ? dir_ + "/" + std::string(name) : std::string();
}

Status RunArtifacts::CreateFolder() const {
  if (!enabled()) {
    return Status::Ok();
  }
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) {
    return Status::Error("cannot create output folder " + dir_ + ": " + ec.message());
  }
  return Status::Ok();
}

Status RunArtifacts::RemoveCheckpoints() const {
  if (!enabled()) {
    return Status::Ok();
  }
  for (const std::string& path :
       {Path(kCheckpointFile), PreviousCheckpointPath(Path(kCheckpointFile))}) {
    std::error_code ec;
    std::filesystem::remove(path, ec);
    if (ec) {
      return Status::Error("cannot remove the old checkpoint " + path + ": " + ec.message());
    }
  }
  return Status::Ok();
}

Status RunArtifacts::WriteConfig(const config::RunConfig& cfg) const {
  return enabled() ? WriteTextFile(Path(kConfigFile), config::ToText(cfg)) : Status::Ok();
}

StatusOr<config::RunConfig> RunArtifacts::ReadConfig(const std::string& dir) {
  const std::string path = dir + "/" + kConfigFile;
  if (!FileExists(path)) {
    return Status::Error("no saved configuration in " + dir + " (" + path +
                         " is missing: is it a run folder?)");
  }
  auto cfg = config::BuildConfig(path, config::TASK_UNSPECIFIED, {});
  if (!cfg.ok()) {
    return Status::Error("the saved configuration is unusable: " + cfg.status().message());
  }
  return cfg;
}

Status RunArtifacts::WritePolicy(const model::PolicyProto& policy) const {
  return enabled() ? WriteBinaryProto(Path(kPolicyFile), policy) : Status::Ok();
}

Status RunArtifacts::WriteCheckpoint(std::string_view kind,
                                     const model::CheckpointProto& checkpoint) const {
  return enabled() ? airdrop::WriteCheckpoint(Path(kCheckpointFile), kind, checkpoint)
                   : Status::Ok();
}

StatusOr<std::string> RunArtifacts::ReadCheckpoint(std::string_view kind,
                                                   model::CheckpointProto* checkpoint) const {
  if (!enabled()) {
    return Status::Error("no run folder to read a checkpoint from");
  }
  return ReadNewestCheckpoint(Path(kCheckpointFile), kind, checkpoint);
}

Status RunArtifacts::WriteReport(const config::RunConfig& cfg, const RunSummary& summary) const {
  return enabled() ? WriteTextFile(Path(kReportFile), ReportJson(cfg, summary)) : Status::Ok();
}

Status RunArtifacts::WriteProcessSummary(std::string_view name,
                                         const model::ProcessSummary& summary) const {
  return enabled() ? WriteSummaryJson(Path(name), summary) : Status::Ok();
}

}  // namespace airdrop
