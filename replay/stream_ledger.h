// StreamLedger: the replay's accounting of the actors' transition streams,
// which decides what becomes of each batch before its content is looked at.
//
// A stream is one actor incarnation ("actor-1" with its random incarnation
// id, keyed "actor-1/<16 hex digits>"): a restarted actor is a new stream,
// never a continuation of its predecessor's. A stream's batches carry
// consecutive transitions: batch k starts at first_transition, the
// transitions the incarnation sent before it. The ledger holds each
// stream's next position (the batch and the transition it expects next) and
// the transitions stored from it, and judges a batch by where it starts:
//   - kStore: where the stream expects it (or a new stream's first batch
//     at transition 0);
//   - kDuplicate: entirely before the stream's next transition: an actor
//     re-sends what the acks did not cover yet when this replay comes back or
//     restarts; held already, so ignored and acknowledged again;
//   - kOverlap: starts before the next transition but reaches past it;
//   - kGap: starts after the next transition. An actor re-sends whatever
//     is not acknowledged, so within one replay incarnation a gap is never
//     legitimate;
//   - kStoreAfterRestart: the first batch of a stream this replay
//     incarnation sees after it restored a checkpoint, skipping ahead: what
//     the actor sent to the earlier incarnation after its last checkpoint is
//     lost with the restart (Verdict::lost), the batch is stored;
//   - kBeyondMaxStreamGap: as kStoreAfterRestart, but farther ahead than
//     replay.max_stream_gap: no actor's restart explains that.
// Overlaps and gaps are not data of the stream: they are rejected and the
// stream does not move. A stored batch, or one admitted and then rejected
// for its content, advances the stream (Record): it arrived, and re-sending
// it would not help.
//
// Acknowledgements: the next transition of every stream this replay
// incarnation took a batch of (stored, rejected for its content or a
// duplicate); a restored stream is acknowledged once its actor is heard of
// again.
//
// State: the positions are a plain value (State) the service checkpoints;
// what this incarnation has seen is not part of it.
// Thread-safety: none (a value type); the replay service guards it with its
// summary lock.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace airdrop::replay {

// A batch's header: who sent it and where in its stream it lies.
struct BatchHeader {
  std::string actor;  // e.g. "actor-1"
  uint64_t incarnation = 0;
  uint64_t sequence_number = 0;
  uint64_t first_transition = 0;
  uint64_t count = 0;  // transitions it accounts for (TransitionsClaimed)
};

// One stream's position, as the checkpoint holds it.
struct StreamPosition {
  uint64_t next_sequence = 0;    // the batch expected next
  uint64_t next_transition = 0;  // its first_transition, if nothing is lost
  uint64_t received = 0;         // transitions stored from this stream
  bool operator==(const StreamPosition&) const = default;
};

struct StreamVerdict {
  enum class Code {
    kStore,
    kStoreAfterRestart,
    kDuplicate,
    kOverlap,
    kGap,
    kBeyondMaxStreamGap,
  };
  Code code = Code::kStore;
  uint64_t expected = 0;  // the stream's next transition when the batch came
  uint64_t lost = 0;      // kStoreAfterRestart: transitions lost with the restart

  // The batch goes on to the content checks and the table.
  bool admitted() const { return code == Code::kStore || code == Code::kStoreAfterRestart; }
  // Not data of the stream: rejected without moving it.
  bool rejected() const { return !admitted() && code != Code::kDuplicate; }
};

// The report key of a rejection ("overlaps what the stream holds", ...), or
// a description of a verdict that is not one.
const char* VerdictText(StreamVerdict::Code code);
// The report key of the transitions a kStoreAfterRestart verdict counts.
inline constexpr const char* kLostWithRestart = "lost with a replay restart";

// The position a stream's actor is told (airdrop/acks).
struct StreamAck {
  uint64_t producer_incarnation = 0;
  uint64_t next_transition = 0;
  bool operator==(const StreamAck&) const = default;
};

// What became of an admitted batch.
enum class BatchOutcome { kStored, kRejectedForContent };

struct StreamLedgerOptions {
  double max_stream_gap = 1e7;  // replay.max_stream_gap
};

class StreamLedger {
 public:
  using State = std::map<std::string, StreamPosition>;  // by stream key

  explicit StreamLedger(StreamLedgerOptions options) : options_(options) {}

  // "actor-1/00000000000000ab".
  static std::string StreamKey(const std::string& actor, uint64_t incarnation);

  // The positions of a checkpoint, replacing any held: from now on the
  // first batch of each stream may skip ahead (kStoreAfterRestart).
  void Restore(const State& state);
  const State& state() const { return streams_; }

  // Judges a batch. A duplicate makes its stream one to acknowledge; nothing
  // else changes until Record.
  StreamVerdict Admit(const BatchHeader& batch);
  // The end of an admitted batch: stored in the table, or rejected for its
  // content. Either way the stream moves past it and is acknowledged.
  void Record(const BatchHeader& batch, BatchOutcome outcome);

  // The streams to acknowledge, at most `max_streams`, in key order.
  std::vector<StreamAck> Acks(size_t max_streams) const;
  // Verdicts of this incarnation with `code`.
  uint64_t count(StreamVerdict::Code code) const;

 private:
  StreamLedgerOptions options_;
  State streams_;
  bool restored_ = false;
  // Streams this incarnation took a batch of (acknowledged; no longer
  // allowed to skip ahead).
  std::set<std::string> synced_;
  std::map<StreamVerdict::Code, uint64_t> counts_;
};

}  // namespace airdrop::replay
