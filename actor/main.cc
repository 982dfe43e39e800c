// airdrop-actor: rollout process of the cluster (see actor/actor_app.h).
#include <cstdio>

#include "actor/actor_app.h"
#include "common/runtime/cli.h"
#include "common/runtime/shutdown.h"

int main(int argc, char** argv) {
  using airdrop::Status;
  airdrop::cli::FlagParser parser("airdrop-actor",
                                  "Simulates UAV episodes with the current policy plus OU noise "
                                  "and publishes transitions over DDS.");
  airdrop::cli::RunFlags run;
  run.Register(&parser);
  airdrop::cli::ProcessFlags process;
  process.Register(&parser, "folder for the exit summary actor-I.json");
  airdrop::ActorOptions o;
  parser.AddValue("index", "I", "actor index (0..9999): its exploration stream and name actor-I",
                  [&](const std::string& v) {
                    auto n = airdrop::cli::ParseInt(v, 0, 9999);
                    if (!n.ok()) return n.status();
                    o.index = static_cast<int>(*n);
                    return Status::Ok();
                  });
  parser.AddValue("noise-scale", "X", "multiplies the OU sigma for this actor (default 1)",
                  [&](const std::string& v) {
                    auto x = airdrop::cli::ParseDouble(v);
                    if (!x.ok()) return x.status();
                    if (*x < 0) return Status::Error("must be >= 0");
                    o.noise_scale = *x;
                    return Status::Ok();
                  });
  parser.AddValue("publish-batch", "N",
                  "transitions per published message (default 4 * replay.batch_size, at most "
                  "replay.max_batch_transitions)",
                  [&](const std::string& v) {
                    auto n = airdrop::cli::ParseInt(v, 1, 65536);
                    if (!n.ok()) return n.status();
                    o.publish_batch = static_cast<int>(*n);
                    return Status::Ok();
                  });
  parser.AddValue("restart", "N",
                  "times this actor index was restarted before (it then explores new episodes)",
                  [&](const std::string& v) {
                    auto n = airdrop::cli::ParseInt(v, 0, 1000000);
                    if (!n.ok()) return n.status();
                    o.restart = static_cast<int>(*n);
                    return Status::Ok();
                  });
  return airdrop::cli::ParseAndRun(parser, run, process, o, argc, argv, "airdrop-actor",
                                   [](const airdrop::config::RunConfig& cfg, const auto& options) {
                                     airdrop::ActorApp app(cfg, options);
                                     return airdrop::RunApp(app);  // SIGINT/SIGTERM: app.stop()
                                   });
}
