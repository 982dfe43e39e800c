#include "learner/run_artifacts.h"

#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <system_error>

#include "common/base/file_io.h"
#include "common/config/config.h"
#include "common/runtime/checkpoint_file.h"
#include "common/runtime/incarnation.h"
#include "common/runtime/process_summary.h"

namespace airdrop {

namespace {

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", v);
  return text;
}

// {"key": value, ...} in the order given; `quote_keys` escapes '"' and '\\'.
template <typename Pairs, typename Format>
std::string JsonObject(const Pairs& pairs, bool quote_keys, Format format) {
  std::string json;
  for (const auto& [name, value] : pairs) {
    std::string key;
    for (char c : name) {
      if (quote_keys && (c == '"' || c == '\\')) key += '\\';
      key += c;
    }
    json += (json.empty() ? "" : ", ") + ("\"" + key + "\": " + format(value));
  }
  return "{" + json + "}";
}

std::string Count(uint64_t n) { return std::to_string(n); }

uint64_t Total(const std::map<std::string, uint64_t>& counts) {
  uint64_t total = 0;
  for (const auto& [reason, n] : counts) total += n;
  return total;
}

// The lines a cluster run adds after "transitions".
std::string ClusterJson(const ClusterAccounting& c, uint32_t resumes) {
  return "\"dropped_by_reason\": " + JsonObject(c.dropped_by_reason, true, Count) +
         ", \"transitions_accounted\": " + (c.transitions_accounted ? "true" : "false") +
         ",\n  \"actor_incarnations\": " + Count(c.actor_incarnations) +
         ", \"killed_actor_incarnations\": " + Count(c.killed_actor_incarnations) +
         ", \"transitions_unaccounted\": " + Count(c.transitions_unaccounted) +
         ",\n  \"resumes\": " + Count(resumes) +
         ", \"replay_resumes\": " + Count(c.replay_resumes) +
         ", \"restarts\": " + JsonObject(c.restarts, false, Count) +
         ",\n  \"ignored_samples\": " + Count(Total(c.ignored_by_reason)) +
         ", \"ignored_by_reason\": " + JsonObject(c.ignored_by_reason, true, Count) +
         ",\n  \"rejected_samples\": " + Count(Total(c.rejected_by_reason)) +
         ", \"rejected_by_reason\": " + JsonObject(c.rejected_by_reason, true, Count) +
         ",\n  \"cpu_seconds\": " + JsonObject(c.cpu_seconds, false, Number) +
         ",\n  \"learner_update_seconds\": " + Number(c.learner_update_seconds) +
         ", \"learner_utilisation\": " + Number(c.learner_utilisation);
}

// The cluster's summaries added up (RunArtifacts::WriteClusterReport).
StatusOr<RunSummary> SumClusterSummaries(const std::string& dir, const config::RunConfig& cfg,
                                         const ClusterRun& run) {
  RunSummary summary;
  summary.replay = cfg.replay().prioritized() ? "per" : "uniform";
  summary.actors = 0;
  ClusterAccounting& c = summary.cluster.emplace();
  c.restarts = run.restarts;
  std::set<std::string> actor_names;
  std::map<std::string, uint64_t> sent_by_stream;  // "actor-1/<hex>" -> sent
  std::set<std::string> rejoined;                  // streams of actors that left to rejoin
  std::optional<model::ProcessSummary> replay;
  uint64_t actor_incarnations = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".json" || name == kReportFile) continue;
    auto s = ReadSummaryJson(entry.path().string());
    if (!s.ok()) return s.status();
    for (const auto& [reason, n] : s->ignored_by_reason()) {
      c.ignored_by_reason[s->role() + ": " + reason] += n;
    }
    for (const auto& [reason, n] : s->rejected_by_reason()) {
      c.rejected_by_reason[s->role() + ": " + reason] += n;
    }
    c.cpu_seconds[s->role()] += s->cpu_user_seconds() + s->cpu_system_seconds();
    if (s->role() == "learner") c.learner_update_seconds = s->update_seconds();
    if (s->role() == "actor") {
      actor_names.insert(s->process());
      ++actor_incarnations;
      summary.transitions.sent += s->transitions_sent();
      const std::string stream = s->process() + "/" + IncarnationHex(s->incarnation());
      sent_by_stream[stream] = s->transitions_sent();
      if (s->exit_reason() == "rejoin") rejoined.insert(stream);
    } else if (s->role() == "replay") {
      replay = *s;
    } else if (s->role() == "learner") {
      summary.episodes = s->episodes();
      summary.env_steps = s->env_steps();
      summary.learner_updates = s->learner_updates();
      summary.wall_seconds = s->wall_seconds();
      summary.train_win_rate = s->train_win_rate();
      summary.resumes = static_cast<uint32_t>(s->resumes());
    }
  }
  summary.actors = static_cast<int>(actor_names.size());
  if (replay) {
    summary.transitions.received = replay->transitions_received();
    summary.transitions.dropped = replay->transitions_dropped();
    c.replay_resumes = replay->resumes();
    for (const auto& [reason, count] : replay->dropped_by_reason()) {
      c.dropped_by_reason[reason] += count;
    }
    for (const auto& [stream, seen] : replay->seen_by_incarnation()) {
      if (!sent_by_stream.count(stream)) {
        ++c.killed_actor_incarnations;
        summary.transitions.sent += seen;
      }
    }
    for (const auto& [stream, sent] : sent_by_stream) {
      const auto it = replay->seen_by_incarnation().find(stream);
      const uint64_t seen = it == replay->seen_by_incarnation().end() ? 0 : it->second;
      if (sent <= seen) continue;
      if (rejoined.count(stream)) {
        c.dropped_by_reason["in flight when a paused actor left to rejoin"] += sent - seen;
        summary.transitions.dropped += sent - seen;
      } else if (replay->resumes() > 0) {
        c.dropped_by_reason["lost with a replay restart"] += sent - seen;
        summary.transitions.dropped += sent - seen;
      } else {
        c.transitions_unaccounted += sent - seen;
      }
    }
  }
  c.actor_incarnations = actor_incarnations + c.killed_actor_incarnations;
  c.transitions_accounted =
      summary.transitions.received + summary.transitions.dropped == summary.transitions.sent;
  // The learner's own wall time, before the cluster's replaces it.
  c.learner_utilisation =
      summary.wall_seconds > 0 ? c.learner_update_seconds / summary.wall_seconds : 0;
  if (run.wall_seconds >= 0) summary.wall_seconds = run.wall_seconds;
  return summary;
}

}  // namespace

std::string ReportJson(const config::RunConfig& cfg, const RunSummary& s) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"task\": \"" << config::TaskName(cfg.task()) << "\",\n";
  o << "  \"replay\": \"" << s.replay << "\",\n";
  o << "  \"actors\": " << s.actors << ",\n";
  o << "  \"seed\": " << cfg.seed() << ",\n";
  o << "  \"episodes\": " << s.episodes << ",\n";
  o << "  \"env_steps\": " << s.env_steps << ",\n";
  o << "  \"learner_updates\": " << s.learner_updates << ",\n";
  o << "  \"wall_seconds\": " << Number(s.wall_seconds) << ",\n";
  o << "  \"train_win_rate\": " << Number(s.train_win_rate) << ",\n";
  o << "  \"policy\": \"" << s.policy_source << "\",\n";
  o << "  \"eval\": " << s.eval.ToJson() << ",\n";
  o << "  \"transitions\": {\"sent\": " << s.transitions.sent
    << ", \"received\": " << s.transitions.received << ", \"dropped\": " << s.transitions.dropped
    << "},\n";
  // A cluster run's "resumes" stands among its accounting.
  if (s.cluster) {
    o << "  " << ClusterJson(*s.cluster, s.resumes) << ",\n";
  } else {
    o << "  \"resumes\": " << s.resumes << ",\n";
  }
  o << "  \"config\": " << config::ToJson(cfg) << "\n";
  o << "}\n";
  return o.str();
}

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
  return enabled() ? WriteFileAtomic(Path(kConfigFile), config::ToText(cfg)) : Status::Ok();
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
  return enabled() ? WriteFileAtomic(Path(kReportFile), ReportJson(cfg, summary)) : Status::Ok();
}

Status RunArtifacts::WriteClusterReport(const config::RunConfig& cfg, const EvalResult& eval,
                                        const std::string& policy_source,
                                        const ClusterRun& run) const {
  if (!enabled()) {
    return Status::Ok();
  }
  auto summary = SumClusterSummaries(dir_, cfg, run);
  if (!summary.ok()) {
    return summary.status();
  }
  summary->eval = eval;
  summary->policy_source = policy_source;
  return WriteReport(cfg, *summary);
}

Status RunArtifacts::WriteProcessSummary(std::string_view name,
                                         const model::ProcessSummary& summary) const {
  return enabled() ? WriteSummaryJson(Path(name), summary) : Status::Ok();
}

}  // namespace airdrop
