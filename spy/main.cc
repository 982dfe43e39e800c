// airdrop-spy: prints the samples on airdrop's DDS topics (see spy.h, --help).
//
// main parses flags (exit 2 on a bad flag or, with --secure, a missing
// security file; exit 1 if a DDS entity cannot be created), runs the Spy on a thread and turns
// SIGINT/SIGTERM into Spy::Stop(). Signals are blocked in every thread and taken synchronously with
// sigwait() here, so no handler runs in signal context; the app thread sends SIGUSR1 to main when
// Run() returns. A second SIGINT/SIGTERM while stopping exits at once.
#include <pthread.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <iostream>
#include <memory>
#include <thread>

#include "common/runtime/cli.h"
#include "spy/spy.h"

int main(int argc, char** argv) {
  auto parsed = airdrop::dds::spy::ParseArgs(argc, argv);
  if (!parsed.ok()) {
    std::fprintf(stderr, "airdrop-spy: %s\n", parsed.status().message().c_str());
    return 2;
  }
  if (parsed->help) {
    std::fputs(airdrop::dds::spy::Usage().c_str(), stdout);
    return 0;
  }
  if (parsed->version) {
    std::printf("airdrop-spy %s\n", airdrop::cli::Version());
    return 0;
  }
  if (parsed->log_level >= 0) {
    spdlog::set_level(static_cast<spdlog::level::level_enum>(parsed->log_level));
  }
  // Before any DDS entity: a missing identity file is a usage error, not a crash.
  if (const airdrop::Status security = airdrop::dds::spy::CheckSecurityFiles(*parsed);
      !security.ok()) {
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

  // Before any thread exists (Fast DDS starts its own in the Spy), so all inherit it.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::unique_ptr<airdrop::dds::spy::Spy> spy;
  try {
    spy = std::make_unique<airdrop::dds::spy::Spy>(*parsed, std::cout);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "airdrop-spy: %s\n", error.what());
    return 1;
  }

  const pthread_t main_thread = pthread_self();
  std::thread app([&] {
    spy->Run();
    pthread_kill(main_thread, SIGUSR1);
  });

  bool stopping = false;
  while (true) {
    int signal_number = 0;
    if (sigwait(&signals, &signal_number) != 0) {
      continue;
    }
    if (signal_number == SIGUSR1) {
      break;  // Run() returned
    }
    if (stopping) {
      std::_Exit(128 + signal_number);
    }
    stopping = true;
    spy->Stop();
  }
  app.join();
  spy.reset();
  std::cout.flush();
  return 0;
}
