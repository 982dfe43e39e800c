// RateLimiter: keeps the ratio of samples to inserts near a target, as
// Reverb's SampleToInsertRatio does. spec §4 turns the paper's "learn
// every K env steps with a batch of k" into k/K samples per insert, counted
// over all actors, with a small tolerance so that neither side stalls.
//
// It is a ledger of counts; it stores no data and never blocks. The owner (the
// replay table) records every insert, sample and deletion, and asks
// CanInsert/CanSample before an operation it wants to rate-limit.
//
// Semantics (counts are items, not calls):
//   size      = inserts - deletes                 (items in the table)
//   diff      = inserts * samples_per_insert - samples
//   min_diff  = samples_per_insert * min_size_to_sample - error_buffer
//   max_diff  = samples_per_insert * min_size_to_sample + error_buffer
//   CanSample(n) iff size >= min_size_to_sample  and  diff - n >= min_diff
//   CanInsert(n) iff size <  min_size_to_sample                (warm-up)
//                 or diff + n * samples_per_insert <= max_diff
// The window is centred on the diff reached at the end of warm-up, so after
// warm-up the sampler may run up to error_buffer samples ahead of, and the
// inserters up to error_buffer samples' worth behind, the target ratio.
// During warm-up a whole insert call is admitted even if it overshoots
// min_size_to_sample (an actor's batch is never split or stalled there).
//
// Liveness: once warm, CanInsert(n) or CanSample(m) always holds if
// 2 * error_buffer >= n * samples_per_insert + m; IsDeadlockFree(n, m) checks
// this for the batch sizes a deployment uses. Create() only insists on
// error_buffer >= max(1, samples_per_insert), Reverb's rule, which makes
// single-item inserts and samples live.
//
// Thread-safety: none (a value type). The replay table calls it under its lock.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/base/status.h"

namespace airdrop::replay {

class RateLimiter {
 public:
  // samples_per_insert: target samples per inserted item, finite and > 0
  //   (1.0 for the paper's k samples every K steps with k = K).
  // min_size_to_sample: items the table must hold before any sample, >= 1.
  // error_buffer: tolerance in samples around the target, finite and
  //   >= max(1, samples_per_insert).
  // Fails with a Status naming the offending parameter.
  static StatusOr<RateLimiter> Create(double samples_per_insert, std::uint64_t min_size_to_sample,
                                      double error_buffer);

  // True if sampling `n` items now keeps the ratio within the window.
  bool CanSample(std::size_t n) const;
  // True if inserting `n` items now keeps the ratio within the window.
  bool CanInsert(std::size_t n) const;

  // Records operations, whether or not they were allowed (a raw insert that
  // bypasses the check still counts). Delete records evictions; requires
  // n <= size().
  void Insert(std::size_t n);
  void Sample(std::size_t n);
  void Delete(std::size_t n);

  // Checkpoint support: sets the three counts at once, as if that many
  // operations had been recorded, so a restored table resumes with the same
  // verdicts. Fails, changing nothing, unless deletes <= inserts.
  Status RestoreCounts(std::uint64_t inserts, std::uint64_t samples, std::uint64_t deletes);

  // True if, once warm, an insert of `insert_batch` items or a sample of
  // `sample_batch` items is always allowed (see Liveness above). Sufficient,
  // not necessary: with integral counts a slightly narrower window (by one
  // sample) can also be live.
  bool IsDeadlockFree(std::size_t insert_batch, std::size_t sample_batch) const;

  std::uint64_t inserts() const { return inserts_; }
  std::uint64_t samples() const { return samples_; }
  std::uint64_t deletes() const { return deletes_; }
  std::uint64_t size() const { return inserts_ - deletes_; }
  // inserts * samples_per_insert - samples.
  double diff() const;

  double samples_per_insert() const { return samples_per_insert_; }
  std::uint64_t min_size_to_sample() const { return min_size_to_sample_; }
  double error_buffer() const { return error_buffer_; }
  double min_diff() const { return min_diff_; }
  double max_diff() const { return max_diff_; }

 private:
  RateLimiter(double samples_per_insert, std::uint64_t min_size_to_sample, double error_buffer);

  double samples_per_insert_;
  std::uint64_t min_size_to_sample_;
  double error_buffer_;
  double min_diff_;
  double max_diff_;
  std::uint64_t inserts_ = 0;
  std::uint64_t samples_ = 0;
  std::uint64_t deletes_ = 0;
};

}  // namespace airdrop::replay
