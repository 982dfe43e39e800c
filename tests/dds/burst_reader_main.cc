// Test helper for lossless_burst_test: a separate process that reads
// airdrop/transitions and checks that every writer's batches arrive exactly
// once and in order (sequence_number 0, 1, 2, ... per actor_id), with intact
// contents. Prints one summary line and exits 0 only if all is well.
//
// usage: airdrop_dds_burst_reader DOMAIN WRITERS BATCHES_PER_WRITER
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <string>
#include <vector>

#include "common/dds/messages.h"
#include "common/dds/participant.h"

namespace {

// The writer fills each batch so its contents can be checked: every state
// value of batch s is s + index / 1000 (see lossless_burst_test.cc).
bool ContentsIntact(const airdrop::msg::TransitionBatch& batch, std::string& why) {
  const std::size_t values = std::size_t{batch.count()} * batch.state_dim();
  if (batch.states().size() != values || batch.next_states().size() != values ||
      batch.rewards().size() != batch.count() || batch.terminals().size() != batch.count()) {
    why = "bad array sizes";
    return false;
  }
  const float base = static_cast<float>(batch.sequence_number() % 1000);
  if (batch.states().front() != base || batch.next_states().back() != base + 1.0f) {
    why = "bad array contents";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s DOMAIN WRITERS BATCHES_PER_WRITER\n", argv[0]);
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const std::uint64_t writers = std::strtoull(argv[2], nullptr, 10);
  const std::uint64_t per_writer = std::strtoull(argv[3], nullptr, 10);
  const std::uint64_t expected = writers * per_writer;

  try {
    airdrop::dds::Participant participant(domain, "burst-reader");
    airdrop::dds::TransitionReader reader(participant, airdrop::dds::kTransitions);
    std::printf("ready\n");
    std::fflush(stdout);

    std::map<std::string, std::uint64_t> next_sequence;  // per actor_id
    std::uint64_t received = 0;
    std::uint64_t errors = 0;
    std::uint64_t transitions = 0;
    std::string first_error;
    std::vector<airdrop::msg::TransitionBatch> batches;
    using Clock = std::chrono::steady_clock;
    Clock::time_point first_at{};
    Clock::time_point last_at{};
    const Clock::time_point give_up = Clock::now() + std::chrono::seconds(25);

    while (received < expected && Clock::now() < give_up) {
      if (!reader.Wait(std::chrono::seconds(1))) {
        continue;
      }
      reader.Take(batches, 256);
      for (const auto& batch : batches) {
        if (received == 0) {
          first_at = Clock::now();
        }
        ++received;
        transitions += batch.count();
        std::uint64_t& next = next_sequence[batch.actor_id()];
        std::string why;
        if (batch.sequence_number() != next) {
          why = "actor " + batch.actor_id() + ": got sequence " +
                std::to_string(batch.sequence_number()) + ", expected " + std::to_string(next);
        } else {
          ContentsIntact(batch, why);
        }
        if (!why.empty()) {
          if (errors++ == 0) {
            first_error = why;
          }
        }
        next = batch.sequence_number() + 1;
      }
      last_at = Clock::now();
    }
    const double seconds = std::chrono::duration<double>(last_at - first_at).count();
    std::printf(
        "received=%llu expected=%llu errors=%llu writers_seen=%zu seconds=%.3f "
        "transitions_per_s=%.0f first_error=\"%s\"\n",
        static_cast<unsigned long long>(received), static_cast<unsigned long long>(expected),
        static_cast<unsigned long long>(errors), next_sequence.size(), seconds,
        seconds > 0 ? static_cast<double>(transitions) / seconds : 0.0, first_error.c_str());
    std::fflush(stdout);
    return received == expected && errors == 0 && next_sequence.size() == writers ? 0 : 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "burst reader: %s\n", error.what());
    return 3;
  }
}
