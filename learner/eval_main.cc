// airdrop-eval: the Monte-Carlo test of SPEC 5 for a saved policy or for the
// proportional heading controller, printed readably or as JSON. With
// --run-dir it also adds up the cluster's exit summaries into report.json.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "common/config/config.h"
#include "common/policy/policy.h"
#include "common/rl/baselines.h"
#include "common/rl/evaluation.h"
#include "common/runtime/cli.h"
#include "common/runtime/incarnation.h"
#include "common/runtime/process_summary.h"
#include "common/sim/drop_planner.h"
#include "common/sim/geometry.h"
#include "learner/training_log.h"

namespace {

using airdrop::Status;
using airdrop::StatusOr;

struct Options {
  std::string policy, baseline, run_dir, trace_csv;
  int episodes = -1;
  long long seed = -1;
  int traces = 0;
  bool json = false;
  double wall_seconds = -1;
  std::string replay_name;
  std::string restarts;  // "learner=1,actor-0=2" (run_local.sh's supervisor)
};

// One row per state; the last four columns (the wind the next step applies,
// the run-in heading and the ground track) are SPEC 6's: 0, 0, 0 and psi_deg
// without wind.
Status WriteTraces(const std::string& path, const airdrop::EvalResult& r,
                   const airdrop::EnvParams& params) {
  std::ofstream f(path);
  if (!f) return Status::Error("cannot write " + path);
  f << "episode,step,x,z,psi_deg,ns,target_x,target_z,action,reward,outcome,last,psi_los_deg,"
       "wind_x,wind_z,psi_run_deg,track_deg\n";
  for (const auto& t : r.traces) {
    for (size_t i = 0; i < t.states.size(); ++i) {
      const auto& s = t.states[i];
      const double rad_to_deg = 180.0 / airdrop::kPi;
      f << t.episode << ',' << i << ',' << s.x << ',' << s.z << ',' << s.psi * rad_to_deg << ','
        << s.ns << ',' << s.target_x << ',' << s.target_z << ','
        << (i > 0 ? t.actions[i - 1] : 0.0f) << ',' << (i > 0 ? t.rewards[i - 1] : 0.0f) << ','
        << static_cast<int>(t.outcome) << ',' << (i + 1 == t.states.size() ? 1 : 0) << ','
        << airdrop::Azimuth(s.target_x - s.x, s.target_z - s.z) * rad_to_deg << ',' << s.wind_x
        << ',' << s.wind_z << ',' << s.psi_run * rad_to_deg << ','
        << airdrop::GroundTrack(s, params) * rad_to_deg << '\n';
    }
  }
  return Status::Ok();
}

// The loaded policy as the evaluation's BatchPolicy: its network over the
// batch's columns (whose rows --set cannot change: cli::RunFlags::ApplyToSaved).
airdrop::BatchPolicy PolicyOf(airdrop::Policy* policy) {
  return [policy](const airdrop::ConstMatrixMap& obs, float* actions) {
    AIRDROP_CHECK(obs.rows() == policy->observation_size());
    policy->ActBatch(obs.data(), static_cast<int>(obs.cols()), actions);
  };
}

// "learner=1,actor-0=2" -> {"learner": 1, "actor-0": 2}.
StatusOr<std::string> RestartsJson(const std::string& spec) {
  std::string json;
  std::stringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      return Status::Error("--restarts: '" + item + "' is not NAME=COUNT");
    }
    auto n = airdrop::cli::ParseInt(item.substr(eq + 1), 0, 1000000);
    if (!n.ok()) return Status::Error("--restarts: " + item + ": " + n.status().message());
    if (!json.empty()) json.append(", ");
    json.append("\"").append(item, 0, eq).append("\": ").append(std::to_string(*n));
  }
  return "{" + json + "}";
}

// Adds up the cluster's exit summaries (every incarnation of every process)
// into DIR/report.json. Transition accounting: sent (every actor
// incarnation) == received + dropped (the replay's counts). An actor
// incarnation that was killed wrote no summary: what it sent is what the
// replay saw of its stream. Transitions an actor sent that the replay's
// final incarnation never saw (sent to a replay that crashed after its last
// checkpoint, with nothing later from that stream to reveal the gap) are
// counted as dropped when the replay was restarted, or when the actor left
// to rejoin after a pause longer than the DDS lease (DDS drops a writer's
// unacknowledged samples then); otherwise they stay unaccounted and
// transitions_accounted is false.
Status WriteRunReport(const Options& o, const airdrop::config::RunConfig& cfg,
                      const airdrop::EvalResult& r, const std::string& source) {
  airdrop::RunSummary summary;
  summary.replay = cfg.replay().prioritized() ? "per" : "uniform";
  summary.eval = r;
  summary.policy_source = source;
  summary.actors = 0;
  std::set<std::string> actor_names;
  std::map<std::string, uint64_t> sent_by_stream;  // "actor-1/<hex>" -> sent
  std::set<std::string> rejoined;                  // streams of actors that left to rejoin
  std::optional<airdrop::model::ProcessSummary> replay;
  uint64_t resumes = 0, actor_incarnations = 0;
  // Samples ignored (from outside the run) and rejected (a member's, out of
  // bounds), by "<role>: <topic>: <reason>", kept apart from the run's own
  // transition accounting.
  std::map<std::string, uint64_t> ignored, rejected;
  // CPU seconds (user + system) by role, summed over incarnations.
  std::map<std::string, double> cpu_seconds;
  double update_seconds = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.run_dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".json" || name == "report.json") continue;
    auto s = airdrop::ReadSummaryJson(entry.path().string());
    if (!s.ok()) return s.status();
    for (const auto& [reason, n] : s->ignored_by_reason()) ignored[s->role() + ": " + reason] += n;
    for (const auto& [reason, n] : s->rejected_by_reason()) {
      rejected[s->role() + ": " + reason] += n;
    }
    cpu_seconds[s->role()] += s->cpu_user_seconds() + s->cpu_system_seconds();
    if (s->role() == "learner") update_seconds = s->update_seconds();
    if (s->role() == "actor") {
      actor_names.insert(s->process());
      ++actor_incarnations;
      summary.transitions.sent += s->transitions_sent();
      const std::string stream = s->process() + "/" + airdrop::IncarnationHex(s->incarnation());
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
      resumes = s->resumes();
    }
  }
  summary.actors = static_cast<int>(actor_names.size());
  std::map<std::string, uint64_t> reasons;
  uint64_t killed = 0, unaccounted = 0;
  if (replay) {
    summary.transitions.received = replay->transitions_received();
    summary.transitions.dropped = replay->transitions_dropped();
    for (const auto& [reason, count] : replay->dropped_by_reason()) reasons[reason] += count;
    for (const auto& [stream, seen] : replay->seen_by_incarnation()) {
      if (!sent_by_stream.count(stream)) {
        ++killed;
        summary.transitions.sent += seen;
      }
    }
    for (const auto& [stream, sent] : sent_by_stream) {
      const auto it = replay->seen_by_incarnation().find(stream);
      const uint64_t seen = it == replay->seen_by_incarnation().end() ? 0 : it->second;
      if (sent <= seen) continue;
      if (rejoined.count(stream)) {
        reasons["in flight when a paused actor left to rejoin"] += sent - seen;
        summary.transitions.dropped += sent - seen;
      } else if (replay->resumes() > 0) {
        reasons["lost with a replay restart"] += sent - seen;
        summary.transitions.dropped += sent - seen;
      } else {
        unaccounted += sent - seen;
      }
    }
  }
  auto json_map = [](const std::map<std::string, uint64_t>& m, uint64_t* total) {
    std::string json;
    for (const auto& [reason, count] : m) {
      std::string key;
      for (char c : reason) {
        if (c == '"' || c == '\\') key += '\\';
        key += c;
      }
      json += (json.empty() ? "" : ", ") + ("\"" + key + "\": " + std::to_string(count));
      if (total) *total += count;
    }
    return "{" + json + "}";
  };
  const std::string reasons_json = json_map(reasons, nullptr);
  uint64_t ignored_total = 0, rejected_total = 0;
  const std::string ignored_json = json_map(ignored, &ignored_total);
  const std::string rejected_json = json_map(rejected, &rejected_total);
  const double learner_wall =
      summary.wall_seconds;  // the learner's own, before the cluster's wall replaces it
  auto Num = [](double v) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.6g", v);
    return std::string(text);
  };
  if (o.wall_seconds >= 0) summary.wall_seconds = o.wall_seconds;
  std::string cpu_json = "{";
  for (const auto& [role, seconds] : cpu_seconds) {
    if (cpu_json.size() > 1) cpu_json.append(", ");
    cpu_json.append("\"").append(role).append("\": ").append(Num(seconds));
  }
  cpu_json.append("}");
  const uint64_t accounted = summary.transitions.received + summary.transitions.dropped;
  auto restarts = RestartsJson(o.restarts);
  if (!restarts.ok()) return restarts.status();
  summary.extra_json =
      "\"dropped_by_reason\": " + reasons_json + ", \"transitions_accounted\": " +
      std::string(accounted == summary.transitions.sent ? "true" : "false") +
      ",\n  \"actor_incarnations\": " + std::to_string(actor_incarnations + killed) +
      ", \"killed_actor_incarnations\": " + std::to_string(killed) +
      ", \"transitions_unaccounted\": " + std::to_string(unaccounted) +
      ",\n  \"resumes\": " + std::to_string(resumes) +
      ", \"replay_resumes\": " + std::to_string(replay ? replay->resumes() : 0) +
      ", \"restarts\": " + *restarts +
      ",\n  \"ignored_samples\": " + std::to_string(ignored_total) +
      ", \"ignored_by_reason\": " + ignored_json +
      ",\n  \"rejected_samples\": " + std::to_string(rejected_total) +
      ", \"rejected_by_reason\": " + rejected_json + ",\n  \"cpu_seconds\": " + cpu_json +
      ",\n  \"learner_update_seconds\": " + Num(update_seconds) +
      ", \"learner_utilisation\": " + Num(learner_wall > 0 ? update_seconds / learner_wall : 0);
  return airdrop::WriteTextFile(o.run_dir + "/report.json", airdrop::ReportJson(cfg, summary));
}

}  // namespace

int main(int argc, char** argv) {
  airdrop::cli::FlagParser parser(
      "airdrop-eval",
      "Monte-Carlo test (SPEC 5) of a saved policy or of the proportional "
      "heading controller, on evaluation seeds that training never uses.");
  airdrop::cli::RunFlags run;
  run.Register(&parser);
  Options o;
  parser.AddValue("policy", "FILE", "policy.pb written by a training run",
                  [&](const std::string& v) {
                    o.policy = v;
                    return Status::Ok();
                  });
  parser.AddValue(
      "baseline", "proportional|dubins",
      "evaluate a reference controller instead (needs --task): the proportional "
      "heading controller (SPEC 5), or for drop the Dubins planner (SPEC 6); a "
      "baseline decides every step (agent.action_repeat is the learned agent's)",
      [&](const std::string& v) {
        if (v != "proportional" && v != "dubins") {
          return Status::Error("unknown baseline '" + v + "' (expected proportional or dubins)");
        }
        o.baseline = v;
        return Status::Ok();
      });
  parser.AddValue("eval-episodes", "N", "test episodes (default eval.episodes = 1000)",
                  [&](const std::string& v) {
                    auto n = airdrop::cli::ParseInt(v, 1, 100000000);
                    if (!n.ok()) return n.status();
                    o.episodes = static_cast<int>(*n);
                    return Status::Ok();
                  });
  parser.AddValue("eval-seed", "S", "evaluation seed (default eval.seed)",
                  [&](const std::string& v) {
                    auto n = airdrop::cli::ParseInt(v, 0, std::numeric_limits<long long>::max());
                    if (!n.ok()) return n.status();
                    o.seed = *n;
                    return Status::Ok();
                  });
  parser.AddValue("traces", "N", "keep full trajectories of the first N episodes",
                  [&](const std::string& v) {
                    auto n = airdrop::cli::ParseInt(v, 0, 10000);
                    if (!n.ok()) return n.status();
                    o.traces = static_cast<int>(*n);
                    return Status::Ok();
                  });
  parser.AddValue("trace-csv", "FILE", "write the kept trajectories as CSV",
                  [&](const std::string& v) {
                    o.trace_csv = v;
                    return Status::Ok();
                  });
  parser.AddValue("run-dir", "DIR", "cluster run folder: write DIR/report.json from its summaries",
                  [&](const std::string& v) {
                    o.run_dir = v;
                    return Status::Ok();
                  });
  parser.AddValue("wall-seconds", "SEC", "training wall time to report (run_local.sh measures it)",
                  [&](const std::string& v) {
                    auto x = airdrop::cli::ParseDouble(v);
                    if (!x.ok()) return x.status();
                    o.wall_seconds = *x;
                    return Status::Ok();
                  });
  parser.AddValue("restarts", "NAME=N,...", "process restarts to report (run_local.sh counts them)",
                  [&](const std::string& v) {
                    o.restarts = v;
                    return Status::Ok();
                  });
  parser.AddSwitch("json", "print the result as one JSON object", [&] { o.json = true; });
  int code = 0;
  if (!parser.Parse(argc, argv, &code)) return code;
  if (o.policy.empty() == o.baseline.empty()) {
    std::fprintf(stderr,
                 "airdrop-eval: give exactly one of --policy FILE or --baseline "
                 "proportional|dubins\n");
    return 2;
  }

  airdrop::config::RunConfig cfg;
  std::optional<airdrop::Policy> policy;
  std::string source = "proportional controller";
  if (!o.policy.empty()) {
    airdrop::StatusOr<airdrop::Policy> loaded = airdrop::Policy::Load(o.policy);
    if (!loaded.ok()) {
      std::fprintf(stderr, "airdrop-eval: %s\n", loaded.status().message().c_str());
      return 2;
    }
    auto applied = run.ApplyToSaved(loaded->config());
    if (!applied.ok()) {
      std::fprintf(stderr, "airdrop-eval: %s: %s\n", o.policy.c_str(),
                   applied.status().message().c_str());
      return 2;
    }
    cfg = std::move(applied.value());
    policy = std::move(loaded.value());
    source = policy->note();
  } else {
    auto built = run.Build();
    if (!built.ok()) {
      std::fprintf(stderr, "airdrop-eval: %s\n", built.status().message().c_str());
      return 2;
    }
    cfg = *built;
    // A baseline decides every step, whatever the task's action repeat (as
    // airdrop::BaselineParams): set in the configuration, so the evaluation
    // and the echoed configuration both follow it.
    cfg.mutable_agent()->set_action_repeat(1);
    if (o.baseline == "dubins") {
      if (cfg.task() != airdrop::config::DROP) {
        std::fprintf(stderr,
                     "airdrop-eval: --baseline dubins plans to the run-in heading, which only "
                     "--task drop has (task is %s)\n",
                     airdrop::config::TaskName(cfg.task()).c_str());
        return 2;
      }
      source = "Dubins planner";
    }
  }
  if (run.check_config()) return airdrop::cli::PrintCheckedConfig(cfg, "airdrop-eval");
  // A baseline's configuration says action_repeat 1 (above); a policy
  // decides every eval.action_repeat steps.
  const airdrop::EnvParams params = o.baseline.empty() ? airdrop::EnvParams::ForEvaluation(cfg)
                                                       : airdrop::EnvParams::FromConfig(cfg);
  airdrop::EvalOptions eo;
  eo.episodes = o.episodes > 0 ? o.episodes : cfg.eval().episodes();
  eo.seed = o.seed >= 0 ? static_cast<uint64_t>(o.seed) : cfg.eval().seed();
  eo.trace_episodes = std::max(o.traces, o.trace_csv.empty() ? 0 : 8);
  const airdrop::EvalResult r =
      airdrop::Evaluate(params, eo,
                        o.baseline.empty()       ? PolicyOf(&*policy)
                        : o.baseline == "dubins" ? airdrop::DubinsDropPolicy(params)
                                                 : airdrop::ProportionalPolicy(params));
  if (!o.trace_csv.empty()) {
    if (Status s = WriteTraces(o.trace_csv, r, params); !s.ok()) {
      std::fprintf(stderr, "airdrop-eval: %s\n", s.message().c_str());
      return 1;
    }
  }
  if (!o.run_dir.empty()) {
    if (Status s = WriteRunReport(o, cfg, r, source); !s.ok()) {
      std::fprintf(stderr, "airdrop-eval: %s\n", s.message().c_str());
      return 1;
    }
  }
  if (o.json) {
    std::printf("{\"task\": \"%s\", \"policy\": \"%s\", \"seed\": %llu, \"eval\": %s}\n",
                airdrop::config::TaskName(cfg.task()).c_str(), source.c_str(),
                static_cast<unsigned long long>(eo.seed), r.ToJson().c_str());
  } else {
    std::printf(
        "Monte-Carlo test, task %s, %s: %lld/%lld wins = %.1f%% [%.1f, %.1f] (95%% Wilson), "
        "%lld out of bounds, %lld time-outs, mean %.1f steps to win\n",
        airdrop::config::TaskName(cfg.task()).c_str(), source.c_str(),
        static_cast<long long>(r.wins), static_cast<long long>(r.episodes), 100 * r.win_rate,
        100 * r.ci95.lo, 100 * r.ci95.hi, static_cast<long long>(r.out_of_bounds),
        static_cast<long long>(r.timeouts), r.mean_steps_to_win);
    for (const airdrop::WindBand& band : r.wind_bands) {
      std::printf("  wind %g-%g m/s: %lld/%lld wins = %.1f%%, mean %.1f steps to win\n",
                  band.lo_mps, band.hi_mps, static_cast<long long>(band.wins),
                  static_cast<long long>(band.episodes), 100 * band.win_rate,
                  band.mean_steps_to_win);
    }
  }
  return 0;
}
