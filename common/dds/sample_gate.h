// SampleGate: the publication-identity check of one reader. A sample is used
// only if its writer's participant is a member of this process's run that
// holds its process name (common/runtime/run_roster.h) and has one of the roles
// allowed to write the topic (e.g. only the learner writes weights); every
// other sample is ignored and counted by reason, and the first one of each
// sender and reason is logged. The data's own name fields (actor_id,
// process) are never trusted for this: the apps check them against the
// sender's claims.
//
// Thread-safety: none; one reading thread per gate.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/dds/participant.h"

namespace airdrop::dds {

class SampleGate {
 public:
  SampleGate(const Participant& participant, std::string topic, std::vector<std::string> roles);

  // The sender's claims if its sample may be used, else nullptr (counted).
  const RunClaims* Admit(const ParticipantKey& sender);
  // Counts a sample of an admitted sender that the caller rejects itself
  // (e.g. its actor_id is not the sender's process name).
  void Ignore(const ParticipantKey& sender, const std::string& reason);

  // "topic: reason" -> samples ignored.
  const std::map<std::string, uint64_t>& ignored() const { return ignored_; }
  uint64_t ignored_total() const { return total_; }
  const std::string& last_reason() const { return last_reason_; }

 private:
  const Participant& participant_;
  std::string topic_;
  std::vector<std::string> roles_;
  RunClaims claims_;
  std::map<std::string, uint64_t> ignored_;
  std::set<std::pair<ParticipantKey, std::string>> logged_;
  uint64_t total_ = 0;
  std::string last_reason_;
};

// Adds a gate's counts to `into` (e.g. a ProcessSummary's ignored_by_reason).
template <typename Map>
void AddIgnored(const SampleGate& gate, Map* into) {
  for (const auto& [reason, n] : gate.ignored()) (*into)[reason] += n;
}

}  // namespace airdrop::dds
