// SendWindow: an actor's flow control over its transition stream
// (airdrop/acks): the batches sent that the replay has not said it holds,
// at most `capacity` while the actor runs.
//
// The replay acknowledges, per producer incarnation, the next transition it
// expects; a batch is popped once an ack of this producer covers its last
// transition (acks of other producers, e.g. this actor's predecessor, never
// pop it). The window is sent again, whole (the replay ignores what it
// holds, replay/stream_ledger.h), when:
//   - the replay is back: a new consumer incarnation acknowledges (a
//     restarted replay holds only what its checkpoint had), or the caller
//     says so (a replay back from a pause drops what it received just
//     before; PeerWatch sees that, not the acks);
//   - no ack has progressed for kAckOverdueAfter (the replay's rate limiter
//     may hold acks back that long, or they were lost);
//   - at the stop, kResendAtStopEvery without progress (a batch the replay
//     did not take, e.g. from a restarted actor it still took for an
//     impostor of its predecessor).
// So nothing the actor sent is lost in transit, and the DDS writer never
// needs to block (its history is larger than the window).
//
// AckProgress is the part that does not depend on what a batch is;
// SendWindow<Batch> adds the batches, opaque values (the actor's DDS
// message) with the transitions each covers.
//
// Time is passed in (a steady clock), so the logic is tested without sleeps.
// Thread-safety: none; owned by the actor's loop.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <span>
#include <utility>
#include <vector>

namespace airdrop {

inline constexpr auto kAckOverdueAfter = std::chrono::seconds(3);
inline constexpr auto kResendAtStopEvery = std::chrono::milliseconds(500);

// Batches in flight for a message of `publish_batch` transitions: about 32
// learner batches of `learner_batch` transitions, from 2 to 32 messages.
// What is in flight at the stop is stored without being trained on, so a
// larger window would bend the run's sample to insert ratio.
size_t WindowCapacity(size_t learner_batch, size_t publish_batch);

// One ack message, as plain values: positions by producer incarnation.
struct AckPositions {
  uint64_t consumer_incarnation = 0;
  std::span<const uint64_t> producer_incarnations;
  std::span<const uint64_t> next;  // same length, or cut to the shorter
};

class AckProgress {
 public:
  using Clock = std::chrono::steady_clock;

  AckProgress(uint64_t producer_incarnation, Clock::time_point now)
      : producer_(producer_incarnation), quiet_since_(now) {}

  // Takes an ack: a new consumer incarnation (not the first) asks for a
  // re-send; this producer's position moves forward only.
  void Take(const AckPositions& ack, Clock::time_point now);
  // The transitions acknowledged: everything before this one.
  uint64_t acked() const { return acked_; }
  uint64_t consumer_incarnation() const { return consumer_; }

  // The replay is back (see above): re-send before anything new.
  bool resend_requested() const { return resend_; }
  void set_resend_requested(bool requested) { resend_ = requested; }
  // No ack progress (nor a re-send) for kAckOverdueAfter.
  bool Overdue(Clock::time_point now) const { return now - quiet_since_ > kAckOverdueAfter; }
  // After BeginStop: kResendAtStopEvery without progress nor a re-send.
  bool DueAtStop(Clock::time_point now) const {
    return stopping_ && now - quiet_since_ > kResendAtStopEvery;
  }

  // A re-send starts: the request is met and the clock starts again.
  void Resent(Clock::time_point now);
  // Counts as progress (the window was empty: nothing was overdue).
  void Restart(Clock::time_point now) { quiet_since_ = now; }
  // The actor stops stepping and waits for the last acks.
  void BeginStop(Clock::time_point now);

 private:
  const uint64_t producer_;
  uint64_t consumer_ = 0, acked_ = 0;
  bool resend_ = false, stopping_ = false;
  Clock::time_point quiet_since_;  // the last ack progress or re-send
};

template <typename Batch>
class SendWindow {
 public:
  using Clock = AckProgress::Clock;

  SendWindow(size_t capacity, uint64_t producer_incarnation, Clock::time_point now)
      : capacity_(capacity), progress_(producer_incarnation, now) {}

  size_t capacity() const { return capacity_; }
  size_t size() const { return batches_.size(); }
  bool empty() const { return batches_.empty(); }
  // Wait for acks before sending more.
  bool full() const { return batches_.size() >= capacity_; }
  // At the stop the replay stores without its rate limiter: twice the
  // window may be in flight.
  bool full_at_stop() const { return batches_.size() >= 2 * capacity_; }

  // A batch just sent, of transitions [first_transition, first_transition + count).
  void Push(uint64_t first_transition, uint64_t count, Batch batch, Clock::time_point now) {
    if (batches_.empty()) progress_.Restart(now);
    batches_.push_back({first_transition + count, std::move(batch)});
  }
  // Takes an ack and pops the batches it covers.
  void TakeAck(const AckPositions& ack, Clock::time_point now) {
    progress_.Take(ack, now);
    while (!batches_.empty() && batches_.front().end <= progress_.acked()) batches_.pop_front();
  }

  bool resend_requested() const { return progress_.resend_requested(); }
  void set_resend_requested(bool requested) { progress_.set_resend_requested(requested); }
  bool Overdue(Clock::time_point now) const { return progress_.Overdue(now); }
  bool DueAtStop(Clock::time_point now) const { return progress_.DueAtStop(now); }
  void BeginStop(Clock::time_point now) { progress_.BeginStop(now); }
  uint64_t acked() const { return progress_.acked(); }

  // Starts a re-send: the batches to send again, oldest first (a copy: acks
  // taken while re-sending pop the window).
  std::vector<Batch> Resend(Clock::time_point now) {
    progress_.Resent(now);
    std::vector<Batch> again;
    again.reserve(batches_.size());
    for (const Entry& e : batches_) again.push_back(e.batch);
    return again;
  }

 private:
  struct Entry {
    uint64_t end;  // the transition after the batch's last
    Batch batch;
  };

  const size_t capacity_;
  AckProgress progress_;
  std::deque<Entry> batches_;
};

}  // namespace airdrop
