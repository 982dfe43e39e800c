// airdrop-eval: the Monte-Carlo test of spec §5 for a saved policy or for the
// proportional heading controller, printed readably or as JSON. With
// --run-dir it also writes the cluster run's report.json
// (learner/run_artifacts.h adds up the processes' exit summaries).
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "common/config/config.h"
#include "common/policy/policy.h"
#include "common/rl/baselines.h"
#include "common/rl/evaluation.h"
#include "common/runtime/checkpoint_file.h"
#include "common/runtime/cli.h"
#include "common/sim/drop_planner.h"
#include "common/sim/geometry.h"
#include "learner/run_artifacts.h"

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
  std::vector<std::pair<std::string, uint64_t>> restarts;  // --restarts
};

// One row per state; the last four columns (the wind the next step applies,
// the run-in heading and the ground track) are spec §6's: 0, 0, 0 and psi_deg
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

// "learner=1,actor-0=2" (run_local.sh's supervisor) -> {{"learner", 1}, {"actor-0", 2}}.
StatusOr<std::vector<std::pair<std::string, uint64_t>>> ParseRestarts(const std::string& spec) {
  std::vector<std::pair<std::string, uint64_t>> restarts;
  std::stringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      return Status::Error("'" + item + "' is not NAME=COUNT");
    }
    auto n = airdrop::cli::ParseInt(item.substr(eq + 1), 0, 1000000);
    if (!n.ok()) return Status::Error(item + ": " + n.status().message());
    restarts.emplace_back(item.substr(0, eq), static_cast<uint64_t>(*n));
  }
  return restarts;
}

}  // namespace

int main(int argc, char** argv) {
  airdrop::cli::FlagParser parser(
      "airdrop-eval",
      "Monte-Carlo test (spec §5) of a saved policy or of the proportional "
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
      "evaluate a reference controller instead, on --task's task: the proportional "
      "heading controller (spec §5), or for drop the Dubins planner (spec §6); a "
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
                    auto restarts = ParseRestarts(v);
                    if (!restarts.ok()) return restarts.status();
                    o.restarts = std::move(restarts.value());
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
    const airdrop::ClusterRun cluster{o.wall_seconds, o.restarts};
    if (Status s = airdrop::RunArtifacts(o.run_dir).WriteClusterReport(cfg, r, source, cluster);
        !s.ok()) {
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
