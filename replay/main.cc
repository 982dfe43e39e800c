// airdrop-replay: the central prioritised replay service (replay/service.h).
#include <cstdio>

#include "common/cli.h"
#include "common/shutdown.h"
#include "replay/service.h"

int main(int argc, char** argv) {
  using airdrop::Status;
  airdrop::cli::FlagParser parser("airdrop-replay",
                                  "Prioritised (or uniform) replay service: stores actors' transitions over "
                                  "DDS and serves rate-limited sampled batches to the learner.");
  airdrop::cli::RunFlags run;
  run.Register(&parser);
  airdrop::cli::ProcessFlags process;
  process.Register(&parser, "folder for the exit summary replay.json");
  airdrop::ReplayServiceOptions o;
  int code = 0;
  if (!parser.Parse(argc, argv, &code)) return code;
  o.domain = process.domain;
  o.qos_file = process.qos_file;
  if (!process.out_dir.empty()) o.out_dir = process.out_dir;
  auto cfg = run.Build();
  if (!cfg.ok()) {
    std::fprintf(stderr, "airdrop-replay: %s\n", cfg.status().message().c_str());
    return 2;
  }
  airdrop::Shutdown::InstallSignalHandlers();
  return airdrop::RunReplayService(*cfg, o);
}
