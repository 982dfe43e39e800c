// ReplayTable: the fixed-capacity experience replay memory D of PER-DDPG
// (paper Algorithm 1, Eqs. 27-31; spec §4).
//
// Composition (Reverb style): the table owns the transition storage and the
// FIFO ring of slots; an injected ItemSelector decides what a sample returns
// (prioritized or uniform) and an injected RateLimiter keeps samples per
// insert near its target.
//
// Items and keys: the i-th transition ever inserted has key i (0, 1, 2, ...)
// and lives in slot key % capacity. When the table is full, an insert evicts
// the oldest item (FIFO). A key stays valid until its item is evicted.
//
// Priorities: callers deal in |delta| (absolute TD errors, >= 0). The table
// stores p = |delta| + priority_eps (Eq. 28) and hands p^alpha to the selector
// (Eq. 27), so alpha = 0 gives uniform replay with the same code. An item
// inserted without a priority gets p = max_priority(): the largest p given to
// any item so far, initially 1.0 (Schaul et al., Algorithm 1).
//
// Validation: every call that takes data validates all of it before changing
// anything. A batch with any NaN/Inf field, a non-0/1 terminal, a NaN, Inf or
// negative priority, or the wrong dimensions is rejected whole with a Status
// naming the field and index, and counted in rejected_batches().
//
// Rate limiting: Insert and Sample are "raw": they ignore the limiter's
// verdict but still record their counts in it. TryInsert / TrySample check
// the limiter and act atomically under the table's lock (waiting up to a
// timeout); WaitUntilCanInsert / WaitUntilCanSample only wait.
//
// Checkpoints: Snapshot() copies the whole state (items, priorities p,
// counters, the limiter's counts) into a ReplayTableSnapshot
// (replay/table_snapshot.h); Restore() rebuilds a fresh table from one, after
// which Insert, Sample and UpdatePriorities behave exactly as on the original
// (same keys and slots, same selector state: the same Rng draws the same
// sample).
//
// Thread-safety: thread-safe. Every public method that reads or changes
// mutable state takes one internal mutex, so calls from DDS listener threads
// and a serving thread may interleave freely; data validation runs before the
// lock is taken. Close() wakes all waiters for shutdown. Each thread passes
// its own Rng and its own SampledBatch. The compiler checks the locking
// (common/base/mutex.h).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/base/mutex.h"
#include "common/base/random.h"
#include "common/base/status.h"
#include "replay/rate_limiter.h"
#include "replay/selectors/interface.h"
#include "replay/table_options.h"
#include "replay/transition_batch.h"

namespace airdrop::replay {

struct ReplayTableSnapshot;  // replay/table_snapshot.h

enum class SelectorKind { kPrioritized, kUniform };

class ReplayTable {
 public:
  using Options = ReplayTableOptions;

  // Builds a table with a selector of the given kind. Fails with a Status
  // naming the field if an option is out of range, or if the limiter's
  // min_size_to_sample exceeds the capacity (sampling could never start).
  static StatusOr<std::unique_ptr<ReplayTable>> Create(const Options& options,
                                                       SelectorKind selector_kind,
                                                       RateLimiter rate_limiter);
  // As above with an injected selector, which must be empty and have
  // Capacity() == options.capacity.
  static StatusOr<std::unique_ptr<ReplayTable>> Create(const Options& options,
                                                       std::unique_ptr<ItemSelector> selector,
                                                       RateLimiter rate_limiter);

  ReplayTable(const ReplayTable&) = delete;
  ReplayTable& operator=(const ReplayTable&) = delete;

  // Stores the batch, evicting the oldest items as needed, whatever the rate
  // limiter says. `abs_td_errors` is null (new items get max_priority()) or
  // holds batch.count values >= 0. On error nothing is stored. An empty batch
  // is a no-op.
  Status Insert(const TransitionBatchView& batch, const float* abs_td_errors) EXCLUDES(mutex_);

  // Insert, but only if the rate limiter allows batch.count inserts, waiting
  // up to `timeout` for it to. Returns true if stored, false if the limiter
  // still refused at the deadline or the table is closed (nothing stored), or
  // the validation error.
  StatusOr<bool> TryInsert(const TransitionBatchView& batch, const float* abs_td_errors,
                           std::chrono::nanoseconds timeout = std::chrono::nanoseconds(0))
      EXCLUDES(mutex_);

  // Draws batch_size items with replacement from the selector into *out, with
  // their probabilities and importance weights for exponent beta in [0, 1].
  // Fails if batch_size is 0, beta is out of range (kInvalidArgument) or the
  // table holds fewer than batch_size items (kOutOfRange: it may later).
  // Does not allocate once *out and the table have seen a batch this large.
  Status Sample(std::size_t batch_size, double beta, Rng& rng, SampledBatch* out) EXCLUDES(mutex_);

  // Sample, but only if the rate limiter allows batch_size samples and the
  // table holds at least batch_size items, waiting up to `timeout`. Returns
  // true if sampled, false on timeout or when closed, or an argument error.
  StatusOr<bool> TrySample(std::size_t batch_size, double beta, Rng& rng, SampledBatch* out,
                           std::chrono::nanoseconds timeout = std::chrono::nanoseconds(0))
      EXCLUDES(mutex_);

  // Sets p = |delta| + eps for each key (paper Algorithm 1, line 13). Keys
  // whose items were evicted are skipped and counted in stale_updates(); a
  // key repeated in one call takes its last value. Fails, updating nothing,
  // if the spans differ in length, a value is NaN, Inf or negative, or a key
  // was never inserted.
  Status UpdatePriorities(std::span<const std::uint64_t> keys, std::span<const float> abs_td_errors)
      EXCLUDES(mutex_);

  // Block until the limiter allows the operation (sampling also needs
  // size() >= batch_size), the timeout passes, or Close() is called. True
  // only if the operation is allowed at return; another thread may act
  // before the caller does (TryInsert/TrySample are the atomic forms).
  bool WaitUntilCanInsert(std::size_t count, std::chrono::nanoseconds timeout) EXCLUDES(mutex_);
  bool WaitUntilCanSample(std::size_t batch_size, std::chrono::nanoseconds timeout)
      EXCLUDES(mutex_);

  // A consistent copy of the whole state, taken under the lock (which is held
  // only for bulk copies of the arrays); safe against concurrent calls.
  ReplayTableSnapshot Snapshot() const EXCLUDES(mutex_);

  // Rebuilds this table from `snapshot`. Only on a fresh table: nothing ever
  // inserted, sampled or rejected (else kFailedPrecondition). Validates first
  // (ValidateSnapshot, then options and rate limiter parameters equal to
  // this table's: kInvalidArgument) and changes nothing on error; the Status
  // names the field. Wakes waiters on success.
  Status Restore(const ReplayTableSnapshot& snapshot) EXCLUDES(mutex_);

  // Wakes every waiter; from now on waits and Try* calls return false at
  // once. Insert, Sample and UpdatePriorities keep working. Idempotent.
  void Close() EXCLUDES(mutex_);
  bool closed() const EXCLUDES(mutex_);

  // Counters (items, not calls, except rejected_batches).
  std::size_t size() const EXCLUDES(mutex_);
  std::uint64_t inserts() const EXCLUDES(mutex_);    // items stored, ever (= next key)
  std::uint64_t samples() const EXCLUDES(mutex_);    // items returned by samples, ever
  std::uint64_t evictions() const EXCLUDES(mutex_);  // items evicted by FIFO
  // Insert/TryInsert calls that failed validation.
  std::uint64_t rejected_batches() const EXCLUDES(mutex_);
  std::uint64_t stale_updates() const EXCLUDES(mutex_);  // priority updates for evicted keys
  double max_priority() const EXCLUDES(mutex_);  // largest p = |delta| + eps so far; 1.0 initially
  // Snapshot of the limiter's counters.
  RateLimiter rate_limiter() const EXCLUDES(mutex_);

  const Options& options() const { return options_; }
  std::size_t capacity() const { return options_.capacity; }

 private:
  ReplayTable(const Options& options, std::unique_ptr<ItemSelector> selector,
              RateLimiter rate_limiter);

  // Validation of caller data; pure, no lock needed.
  Status ValidateBatch(const TransitionBatchView& batch, const float* abs_td_errors) const;
  // The selector's weight for p = |delta| + eps: p^alpha.
  double SelectorPriority(double priority) const;

  // Bodies of Insert/Sample, called with mutex_ held and arguments validated.
  void InsertLocked(const TransitionBatchView& batch, const float* abs_td_errors) REQUIRES(mutex_);
  void SampleLocked(std::size_t batch_size, double beta, Rng& rng, SampledBatch* out)
      REQUIRES(mutex_);
  bool CanSampleLocked(std::size_t batch_size) const REQUIRES(mutex_);
  void CountRejectedBatch() EXCLUDES(mutex_);
  // Restore's checks that need the lock: freshness and limiter parameters.
  Status CheckRestorableLocked(const ReplayTableSnapshot& snapshot) const REQUIRES(mutex_);

  const Options options_;

  mutable Mutex mutex_;
  CondVar changed_;  // signalled on insert, sample, Restore and Close

  std::unique_ptr<ItemSelector> selector_ GUARDED_BY(mutex_) PT_GUARDED_BY(mutex_);
  RateLimiter rate_limiter_ GUARDED_BY(mutex_);
  std::vector<float> states_ GUARDED_BY(mutex_);            // capacity * state_dim
  std::vector<float> actions_ GUARDED_BY(mutex_);           // capacity * action_dim
  std::vector<float> rewards_ GUARDED_BY(mutex_);           // capacity
  std::vector<float> next_states_ GUARDED_BY(mutex_);       // capacity * state_dim
  std::vector<std::uint8_t> terminals_ GUARDED_BY(mutex_);  // capacity
  // capacity; p = |delta| + eps, for Snapshot
  std::vector<double> priorities_ GUARDED_BY(mutex_);
  std::vector<std::size_t> sampled_slots_ GUARDED_BY(mutex_);  // scratch for Sample
  std::vector<std::size_t> update_slots_ GUARDED_BY(mutex_);   // scratch for UpdatePriorities
  std::vector<double> update_priorities_ GUARDED_BY(mutex_);   // scratch for UpdatePriorities
  // Key of the next insert = inserts so far.
  std::uint64_t next_key_ GUARDED_BY(mutex_) = 0;
  // Items held; the oldest key is next_key_ - size_.
  std::size_t size_ GUARDED_BY(mutex_) = 0;
  std::uint64_t samples_ GUARDED_BY(mutex_) = 0;
  std::uint64_t evictions_ GUARDED_BY(mutex_) = 0;
  std::uint64_t rejected_batches_ GUARDED_BY(mutex_) = 0;
  std::uint64_t stale_updates_ GUARDED_BY(mutex_) = 0;
  double max_priority_ GUARDED_BY(mutex_) = 1.0;
  bool closed_ GUARDED_BY(mutex_) = false;
};

}  // namespace airdrop::replay
