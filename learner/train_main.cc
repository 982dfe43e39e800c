// airdrop-train: PER-DDPG in one process (no DDS), to the episode budget,
// then the Monte-Carlo test. Writes metrics, policy and report.json, and
// checkpoints from which `--resume DIR` continues a stopped or crashed run.
// SIGINT and SIGTERM stop the training (common/runtime/shutdown.h): it
// checkpoints, tests the policy and exits 130.
#include <atomic>
#include <cstdio>
#include <string>

#include "common/config/config.h"
#include "common/rl/evaluation.h"
#include "common/runtime/cli.h"
#include "common/runtime/shutdown.h"
#include "learner/local_trainer.h"

namespace {

int Train(const airdrop::config::RunConfig& cfg, const std::string& out_dir, bool resume,
          bool quiet, const std::atomic<bool>& stop) {
  auto trainer = airdrop::LocalTrainer::Create(cfg, out_dir, resume);
  if (!trainer.ok()) {
    std::fprintf(stderr, "airdrop-train: %s\n", trainer.status().message().c_str());
    return 1;
  }
  const airdrop::config::RunConfig& run_cfg = trainer.value()->config();
  const airdrop::LearnerLoop& loop = trainer.value()->loop();
  std::printf("airdrop-train: task=%s replay=%s episodes=%d seed=%llu out=%s\n",
              airdrop::config::TaskName(run_cfg.task()).c_str(),
              run_cfg.replay().prioritized() ? "per" : "uniform", run_cfg.schedule().episodes(),
              static_cast<unsigned long long>(run_cfg.seed()), out_dir.c_str());
  if (resume) {
    std::printf("airdrop-train: resumed from %s at episode %llu (resume %u)\n",
                loop.resumed_from().c_str(), static_cast<unsigned long long>(loop.episodes()),
                loop.resumes());
  }
  auto summary = trainer.value()->Run(
      [&](const airdrop::Progress& p) {
        if (quiet) return;
        std::printf(
            "episode %6llu  steps %9llu  updates %7llu  win(100) %5.1f%%  loss %.4g%s  %.1fs\n",
            static_cast<unsigned long long>(p.episodes),
            static_cast<unsigned long long>(p.env_steps),
            static_cast<unsigned long long>(p.updates), 100.0 * p.recent_win_rate, p.critic_loss,
            p.validation_win_rate >= 0
                ? ("  val " +
                   std::to_string(static_cast<int>(1000 * p.validation_win_rate) / 10.0)
                       .substr(0, 5) +
                   "%")
                      .c_str()
                : "",
            p.wall_seconds);
        std::fflush(stdout);
      },
      &stop);
  if (!summary.ok()) {
    std::fprintf(stderr, "airdrop-train: %s\n", summary.status().message().c_str());
    return 1;
  }
  const auto& e = summary->eval;
  std::printf(
      "Monte-Carlo test (%lld episodes, %s policy): win rate %.1f%% [%.1f, %.1f] (95%% Wilson), "
      "%lld out of bounds, %lld time-outs; trained %llu episodes, %llu updates in %.1fs\n",
      static_cast<long long>(e.episodes), summary->policy_source.c_str(), 100 * e.win_rate,
      100 * e.ci95.lo, 100 * e.ci95.hi, static_cast<long long>(e.out_of_bounds),
      static_cast<long long>(e.timeouts), static_cast<unsigned long long>(summary->episodes),
      static_cast<unsigned long long>(summary->learner_updates), summary->wall_seconds);
  for (const airdrop::WindBand& band : e.wind_bands) {  // spec §6, with wind
    std::printf("  wind %g-%g m/s: %lld/%lld wins = %.1f%%, mean %.1f steps to win\n", band.lo_mps,
                band.hi_mps, static_cast<long long>(band.wins),
                static_cast<long long>(band.episodes), 100 * band.win_rate, band.mean_steps_to_win);
  }
  return stop ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  airdrop::cli::FlagParser parser(
      "airdrop-train", "Trains a UAV policy with PER-DDPG in one process and evaluates it.");
  airdrop::cli::RunFlags run;
  run.Register(&parser);
  std::string out_dir = "runs/train";
  bool quiet = false;
  parser.AddValue("out", "DIR", "output folder (default runs/train)", [&](const std::string& v) {
    out_dir = v;
    return airdrop::Status::Ok();
  });
  parser.AddSwitch("quiet", "print only the final summary", [&] { quiet = true; });
  std::string resume_dir;
  parser.AddValue("resume", "DIR",
                  "continue the run in DIR from its last checkpoint, with the configuration "
                  "saved there (run flags are then ignored)",
                  [&](const std::string& v) {
                    resume_dir = v;
                    return airdrop::Status::Ok();
                  });
  int code = 0;
  if (!parser.Parse(argc, argv, &code)) return code;
  auto cfg = run.Build();
  if (!cfg.ok()) {
    std::fprintf(stderr, "airdrop-train: %s\n", cfg.status().message().c_str());
    return 2;
  }
  if (run.check_config()) return airdrop::cli::PrintCheckedConfig(*cfg, "airdrop-train");
  const bool resume = !resume_dir.empty();
  if (resume) out_dir = resume_dir;
  std::atomic<bool> stop{false};
  return airdrop::RunUntilStopped([&] { return Train(*cfg, out_dir, resume, quiet, stop); },
                                  [&] { stop.store(true); });
}
