// airdrop-learner: the cluster's learner process (learner/learner_app.h).
#include <cstdio>

#include "common/runtime/cli.h"
#include "common/runtime/shutdown.h"
#include "learner/learner_app.h"

int main(int argc, char** argv) {
  using airdrop::Status;
  airdrop::cli::FlagParser parser(
      "airdrop-learner",
      "DDPG learner: trains on batches from airdrop-replay and broadcasts actor weights.");
  airdrop::cli::RunFlags run;
  run.Register(&parser);
  airdrop::cli::ProcessFlags process;
  process.Register(&parser, "output folder (metrics, checkpoint, policy, learner.json)");
  airdrop::LearnerOptions o;
  parser.AddValue("weights-period", "N", "learner updates between weight broadcasts (default 1)",
                  [&](const std::string& v) {
                    auto n = airdrop::cli::ParseInt(v, 1, 1000000);
                    if (!n.ok()) return n.status();
                    o.weights_period = static_cast<int>(*n);
                    return Status::Ok();
                  });
  parser.AddValue(
      "weights-min-interval", "SEC",
      "at least this long between two weight broadcasts (default 0.005; 0: every --weights-period)",
      [&](const std::string& v) {
        auto x = airdrop::cli::ParseDouble(v);
        if (!x.ok()) return x.status();
        if (!(*x >= 0 && *x <= 60)) return Status::Error("must be in [0, 60]");
        o.weights_min_interval_s = *x;
        return Status::Ok();
      });
  parser.AddValue("minibatches-per-request", "N",
                  "minibatches asked of the replay per sample request (default 4; the replay sends "
                  "as many as its "
                  "rate limiter allows, at least one)",
                  [&](const std::string& v) {
                    auto n = airdrop::cli::ParseInt(v, 1, 4096);
                    if (!n.ok()) return n.status();
                    o.minibatches_per_request = static_cast<int>(*n);
                    return Status::Ok();
                  });
  parser.AddValue("progress-period", "SEC", "seconds between progress lines (default 2)",
                  [&](const std::string& v) {
                    auto x = airdrop::cli::ParseDouble(v);
                    if (!x.ok()) return x.status();
                    if (*x <= 0) return Status::Error("must be > 0");
                    o.progress_period_s = *x;
                    return Status::Ok();
                  });
  return airdrop::cli::ParseAndRun(parser, run, process, o, argc, argv, "airdrop-learner",
                                   [](const airdrop::config::RunConfig& cfg, const auto& options) {
                                     airdrop::LearnerApp app(cfg, options);
                                     return airdrop::RunApp(app);  // SIGINT/SIGTERM: app.stop()
                                   });
}
