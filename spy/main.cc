// airdrop-spy: prints the samples on airdrop's DDS topics (see spy.h, --help).
//
// Exit status: 2 on a bad flag or, with --secure, a missing security file;
// 1 if a DDS entity cannot be created; else 0 once the Spy stops (its count,
// its duration, or SIGINT/SIGTERM through common/runtime/shutdown.h).
#include <cstdio>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <iostream>
#include <memory>

#include "common/runtime/shutdown.h"
#include "spy/app.h"
#include "spy/options.h"

int main(int argc, char** argv) {
  namespace spy = airdrop::dds::spy;
  spy::SpyFlags flags;
  const auto request = flags.Parse(argc, argv);
  if (!request.ok() || *request != airdrop::cli::FlagParser::Request::kRun) {
    return flags.parser().Print(request);
  }
  // Before any DDS entity: a missing identity file is a usage error, not a crash.
  if (const airdrop::Status security = spy::CheckSecurityFiles(flags.options()); !security.ok()) {
    std::fprintf(stderr, "airdrop-spy: --secure: %s\n", security.message().c_str());
    return 2;
  }

  // Stdout carries samples only (it may be JSON lines): Fast DDS logs go to stderr.
  {
    namespace fdds = eprosima::fastdds::dds;
    auto consumer = std::make_unique<fdds::StdoutErrConsumer>();
    consumer->stderr_threshold(fdds::Log::Kind::Info);
    fdds::Log::ClearConsumers();
    fdds::Log::RegisterConsumer(std::move(consumer));
  }

  spy::SpyApp app(flags.options(), std::cout);
  return airdrop::RunApp(app);
}
