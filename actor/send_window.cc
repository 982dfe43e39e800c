#include "actor/send_window.h"

#include <algorithm>

namespace airdrop {

size_t WindowCapacity(size_t learner_batch, size_t publish_batch) {
  return std::clamp<size_t>(32 * learner_batch / publish_batch, 2, 32);
}

void AckProgress::Take(const AckPositions& ack, Clock::time_point now) {
  if (ack.consumer_incarnation != consumer_) {
    // A new replay holds what its checkpoint had: every batch not
    // acknowledged yet goes again. The first one heard of is no news.
    if (consumer_ != 0) resend_ = true;
    consumer_ = ack.consumer_incarnation;
  }
  const size_t n = std::min(ack.producer_incarnations.size(), ack.next.size());
  for (size_t i = 0; i < n; ++i) {
    if (ack.producer_incarnations[i] != producer_) continue;
    if (ack.next[i] > acked_) quiet_since_ = now;
    acked_ = std::max(acked_, ack.next[i]);
  }
}

void AckProgress::Resent(Clock::time_point now) {
  resend_ = false;
  quiet_since_ = now;
}

void AckProgress::BeginStop(Clock::time_point now) {
  stopping_ = true;
  quiet_since_ = std::max(quiet_since_, now);
}

}  // namespace airdrop
