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
  airdrop::ReplayServiceOptions o;
  parser.AddValue("domain", "D", "DDS domain id (0..232, default 0)", [&](const std::string& v) {
    auto n = airdrop::cli::ParseInt(v, 0, 232);
    if (!n.ok()) return n.status();
    o.domain = static_cast<int>(*n);
    return Status::Ok();
  });
  parser.AddValue("qos", "FILE", "Fast DDS XML QoS profiles", [&](const std::string& v) {
    o.qos_file = v;
    return Status::Ok();
  });
  parser.AddValue("out", "DIR", "folder for the exit summary replay.json", [&](const std::string& v) {
    o.out_dir = v;
    return Status::Ok();
  });
  int code = 0;
  if (!parser.Parse(argc, argv, &code)) return code;
  auto cfg = run.Build();
  if (!cfg.ok()) {
    std::fprintf(stderr, "airdrop-replay: %s\n", cfg.status().message().c_str());
    return 2;
  }
  airdrop::Shutdown::InstallSignalHandlers();
  return airdrop::RunReplayService(*cfg, o);
}
