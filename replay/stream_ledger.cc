#include "replay/stream_ledger.h"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>

namespace airdrop::replay {

namespace {

uint64_t IncarnationOfKey(const std::string& key) {
  const size_t slash = key.rfind('/');
  return slash == std::string::npos ? 0 : std::strtoull(key.c_str() + slash + 1, nullptr, 16);
}

}  // namespace

const char* VerdictText(StreamVerdict::Code code) {
  switch (code) {
    case StreamVerdict::Code::kStore:
      return "in sequence";
    case StreamVerdict::Code::kStoreAfterRestart:
      return "skips ahead after a replay restart";
    case StreamVerdict::Code::kDuplicate:
      return "held already";
    case StreamVerdict::Code::kOverlap:
      return "overlaps what the stream holds";
    case StreamVerdict::Code::kGap:
      return "far from the stream's expected next transition";
    case StreamVerdict::Code::kBeyondMaxStreamGap:
      return "farther than replay.max_stream_gap from the stream's checkpoint";
  }
  return "unknown verdict";
}

std::string StreamLedger::StreamKey(const std::string& actor, uint64_t incarnation) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016" PRIx64, incarnation);
  return actor + "/" + hex;
}

void StreamLedger::Restore(const State& state) {
  streams_ = state;
  synced_.clear();
  restored_ = true;
}

StreamVerdict StreamLedger::Admit(const BatchHeader& batch) {
  using Code = StreamVerdict::Code;
  const std::string key = StreamKey(batch.actor, batch.incarnation);
  const auto it = streams_.find(key);
  StreamVerdict v;
  v.expected = it == streams_.end() ? 0 : it->second.next_transition;
  const uint64_t first = batch.first_transition;
  if (it != streams_.end() && first + batch.count <= v.expected) {
    v.code = Code::kDuplicate;
    synced_.insert(key);
  } else if (first < v.expected) {
    v.code = Code::kOverlap;
  } else if (first > v.expected) {
    const bool first_after_restart = restored_ && synced_.count(key) == 0;
    if (!first_after_restart) {
      v.code = Code::kGap;
    } else if (static_cast<double>(first - v.expected) > options_.max_stream_gap) {
      v.code = Code::kBeyondMaxStreamGap;
    } else {
      v.code = Code::kStoreAfterRestart;
      v.lost = first - v.expected;
    }
  }
  ++counts_[v.code];
  return v;
}

void StreamLedger::Record(const BatchHeader& batch, BatchOutcome outcome) {
  const std::string key = StreamKey(batch.actor, batch.incarnation);
  StreamPosition& stream = streams_[key];
  synced_.insert(key);
  stream.next_sequence = std::max(stream.next_sequence, batch.sequence_number + 1);
  stream.next_transition = std::max(stream.next_transition, batch.first_transition + batch.count);
  if (outcome == BatchOutcome::kStored) stream.received += batch.count;
}

std::vector<StreamAck> StreamLedger::Acks(size_t max_streams) const {
  std::vector<StreamAck> acks;
  for (const std::string& key : synced_) {
    if (acks.size() >= max_streams) break;
    const auto it = streams_.find(key);
    if (it == streams_.end()) continue;
    acks.push_back({IncarnationOfKey(key), it->second.next_transition});
  }
  return acks;
}

uint64_t StreamLedger::count(StreamVerdict::Code code) const {
  const auto it = counts_.find(code);
  return it == counts_.end() ? 0 : it->second;
}

}  // namespace airdrop::replay
