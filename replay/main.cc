// airdrop-replay: the central prioritised replay service (replay/service.h).
#include <cstdio>

#include "common/runtime/cli.h"
#include "common/runtime/shutdown.h"
#include "replay/service.h"

int main(int argc, char** argv) {
  using airdrop::Status;
  airdrop::cli::FlagParser parser(
      "airdrop-replay",
      "Prioritised (or uniform) replay service: stores actors' transitions over "
      "DDS and serves rate-limited sampled batches to the learner.");
  airdrop::cli::RunFlags run;
  run.Register(&parser);
  airdrop::cli::ProcessFlags process;
  process.Register(&parser, "folder for the exit summary replay.json");
  airdrop::ReplayServiceOptions o;
  return airdrop::cli::ParseAndRun(parser, run, process, o, argc, argv, "airdrop-replay",
                                   [](const airdrop::config::RunConfig& cfg, const auto& options) {
                                     airdrop::ReplayService app(cfg, options);
                                     return airdrop::RunApp(app);  // SIGINT/SIGTERM: app.stop()
                                   });
}
