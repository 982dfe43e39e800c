#include "replay/replay_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

#include "common/base/limits.h"
#include "replay/selectors/prioritized.h"
#include "replay/selectors/uniform.h"
#include "replay/table_snapshot.h"

namespace airdrop::replay {
namespace {

std::string ToString(double value) {
  if (std::isnan(value)) {
    return "nan";
  }
  if (std::isinf(value)) {
    return value > 0 ? "inf" : "-inf";
  }
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", value);
  return buffer;
}

// Error naming the first non-finite value of a field, or ok.
Status CheckFinite(const char* field, const float* values, std::size_t count,
                   std::size_t per_item) {
  for (std::size_t i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) [[unlikely]] {
      std::string message = std::string("replay: batch.") + field + "[" + std::to_string(i) +
                            "] is " + ToString(values[i]);
      if (per_item > 1) {
        message += " (transition " + std::to_string(i / per_item) + ")";
      }
      return Status::Error(message + "; batch rejected");
    }
  }
  return Status::Ok();
}

// Error naming the first |delta| that is NaN, Inf or negative, or ok.
Status CheckAbsTdErrors(const char* context, const char* field, const float* values,
                        std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    if (!(std::isfinite(values[i]) && values[i] >= 0.0f)) [[unlikely]] {
      return Status::Error(std::string(context) + field + "[" + std::to_string(i) +
                           "] must be finite and >= 0, got " + ToString(values[i]));
    }
  }
  return Status::Ok();
}

Status ValidateOptions(const ReplayTableOptions& options, const RateLimiter& rate_limiter) {
  if (options.capacity < 1) {
    return Status::Error("replay.capacity must be > 0, got " + std::to_string(options.capacity));
  }
  if (options.state_dim < 1) {
    return Status::Error("replay.state_dim must be > 0, got " + std::to_string(options.state_dim));
  }
  if (options.action_dim < 1) {
    return Status::Error("replay.action_dim must be > 0, got " +
                         std::to_string(options.action_dim));
  }
  // The configuration's limits (common/base/limits.h), so that what
  // config validation accepts the table accepts.
  if (!(options.alpha >= limits::kReplayAlphaMin && options.alpha <= limits::kReplayAlphaMax)) {
    return Status::Error("replay.alpha must be in [" + ToString(limits::kReplayAlphaMin) + ", " +
                         ToString(limits::kReplayAlphaMax) + "], got " + ToString(options.alpha));
  }
  if (!(std::isfinite(options.priority_eps) && options.priority_eps > 0.0)) {
    return Status::Error("replay.priority_eps must be finite and > 0, got " +
                         ToString(options.priority_eps));
  }
  if (rate_limiter.min_size_to_sample() > options.capacity) {
    return Status::Error("rate_limiter.min_size_to_sample (" +
                         std::to_string(rate_limiter.min_size_to_sample()) +
                         ") must be <= replay.capacity (" + std::to_string(options.capacity) +
                         "), or sampling could never start");
  }
  return Status::Ok();
}

// Copies `count` items of a ring of `per_item` values per slot, from slot
// `first_slot` on and wrapping around, oldest first to `out`: two bulk copies.
template <typename T>
void CopyFromRing(const std::vector<T>& ring, std::size_t first_slot, std::size_t count,
                  std::size_t per_item, std::vector<T>* out) {
  const std::size_t capacity = ring.size() / per_item;
  const std::size_t head = std::min(count, capacity - first_slot);
  const T* base = ring.data();
  std::copy(base + first_slot * per_item, base + (first_slot + head) * per_item, out->data());
  std::copy(base, base + (count - head) * per_item, out->data() + head * per_item);
}

// The reverse: writes `items` (oldest first) into the ring from `first_slot`.
template <typename T>
void WriteToRing(const std::vector<T>& items, std::size_t first_slot, std::size_t per_item,
                 std::vector<T>* ring) {
  const std::size_t count = items.size() / per_item;
  const std::size_t capacity = ring->size() / per_item;
  const std::size_t head = std::min(count, capacity - first_slot);
  const T* source = items.data();
  std::copy(source, source + head * per_item, ring->data() + first_slot * per_item);
  std::copy(source + head * per_item, source + items.size(), ring->data());
}

Status MismatchError(const char* field, const std::string& snapshot, const std::string& table) {
  return Status::Error(std::string("replay.Restore: snapshot.") + field + " is " + snapshot +
                       ", the table's is " + table);
}

Status CheckSameOptions(const ReplayTableOptions& snapshot, const ReplayTableOptions& table) {
  if (snapshot.capacity != table.capacity) {
    return MismatchError("options.capacity", std::to_string(snapshot.capacity),
                         std::to_string(table.capacity) + " (slots are key % capacity)");
  }
  if (snapshot.state_dim != table.state_dim) {
    return MismatchError("options.state_dim", std::to_string(snapshot.state_dim),
                         std::to_string(table.state_dim));
  }
  if (snapshot.action_dim != table.action_dim) {
    return MismatchError("options.action_dim", std::to_string(snapshot.action_dim),
                         std::to_string(table.action_dim));
  }
  if (snapshot.alpha != table.alpha) {
    return MismatchError("options.alpha", ToString(snapshot.alpha), ToString(table.alpha));
  }
  if (snapshot.priority_eps != table.priority_eps) {
    return MismatchError("options.priority_eps", ToString(snapshot.priority_eps),
                         ToString(table.priority_eps));
  }
  return Status::Ok();
}

}  // namespace

StatusOr<std::unique_ptr<ReplayTable>> ReplayTable::Create(const Options& options,
                                                           SelectorKind selector_kind,
                                                           RateLimiter rate_limiter) {
  AIRDROP_RETURN_IF_ERROR(ValidateOptions(options, rate_limiter));
  std::unique_ptr<ItemSelector> selector;
  switch (selector_kind) {
    case SelectorKind::kPrioritized:
      selector = std::make_unique<PrioritizedSelector>(options.capacity);
      break;
    case SelectorKind::kUniform:
      selector = std::make_unique<UniformSelector>(options.capacity);
      break;
  }
  return Create(options, std::move(selector), rate_limiter);
}

StatusOr<std::unique_ptr<ReplayTable>> ReplayTable::Create(const Options& options,
                                                           std::unique_ptr<ItemSelector> selector,
                                                           RateLimiter rate_limiter) {
  AIRDROP_RETURN_IF_ERROR(ValidateOptions(options, rate_limiter));
  if (selector == nullptr) {
    return Status::Error("replay: selector is null");
  }
  if (selector->Capacity() != options.capacity || selector->Size() != 0) {
    return Status::Error("replay: the selector must be empty with capacity replay.capacity (" +
                         std::to_string(options.capacity) + "), got capacity " +
                         std::to_string(selector->Capacity()) + " holding " +
                         std::to_string(selector->Size()));
  }
  if (rate_limiter.inserts() != 0 || rate_limiter.samples() != 0) {
    return Status::Error("replay: the rate limiter must be fresh (no inserts or samples)");
  }
  return std::unique_ptr<ReplayTable>(new ReplayTable(options, std::move(selector), rate_limiter));
}

ReplayTable::ReplayTable(const Options& options, std::unique_ptr<ItemSelector> selector,
                         RateLimiter rate_limiter)
    : options_(options),
      selector_(std::move(selector)),
      rate_limiter_(rate_limiter),
      states_(options.capacity * options.state_dim),
      actions_(options.capacity * options.action_dim),
      rewards_(options.capacity),
      next_states_(options.capacity * options.state_dim),
      terminals_(options.capacity),
      priorities_(options.capacity) {}

double ReplayTable::SelectorPriority(double priority) const {
  // pow is the slow part of an update; the common exponents have exact
  // shortcuts.
  const double alpha = options_.alpha;
  if (alpha == 0.0) {
    return 1.0;
  }
  if (alpha == 0.5) {
    return std::sqrt(priority);
  }
  if (alpha == 1.0) {
    return priority;
  }
  return std::pow(priority, alpha);
}

Status ReplayTable::ValidateBatch(const TransitionBatchView& batch,
                                  const float* abs_td_errors) const {
  const std::size_t n = batch.count;
  if (batch.state_dim != options_.state_dim) {
    return Status::Error("replay: batch.state_dim is " + std::to_string(batch.state_dim) +
                         ", the table's is " + std::to_string(options_.state_dim));
  }
  if (batch.action_dim != options_.action_dim) {
    return Status::Error("replay: batch.action_dim is " + std::to_string(batch.action_dim) +
                         ", the table's is " + std::to_string(options_.action_dim));
  }
  if (batch.states == nullptr) {
    return Status::Error("replay: batch.states is null");
  }
  if (batch.actions == nullptr) {
    return Status::Error("replay: batch.actions is null");
  }
  if (batch.rewards == nullptr) {
    return Status::Error("replay: batch.rewards is null");
  }
  if (batch.next_states == nullptr) {
    return Status::Error("replay: batch.next_states is null");
  }
  if (batch.terminals == nullptr) {
    return Status::Error("replay: batch.terminals is null");
  }

  const std::size_t state_dim = options_.state_dim;
  const std::size_t action_dim = options_.action_dim;
  AIRDROP_RETURN_IF_ERROR(CheckFinite("states", batch.states, n * state_dim, state_dim));
  AIRDROP_RETURN_IF_ERROR(CheckFinite("actions", batch.actions, n * action_dim, action_dim));
  AIRDROP_RETURN_IF_ERROR(CheckFinite("rewards", batch.rewards, n, 1));
  AIRDROP_RETURN_IF_ERROR(CheckFinite("next_states", batch.next_states, n * state_dim, state_dim));
  for (std::size_t i = 0; i < n; ++i) {
    if (batch.terminals[i] > 1) {
      return Status::Error("replay: batch.terminals[" + std::to_string(i) +
                           "] must be 0 or 1, got " + std::to_string(batch.terminals[i]) +
                           "; batch rejected");
    }
  }
  if (abs_td_errors != nullptr) {
    if (Status s = CheckAbsTdErrors("replay: ", "priorities", abs_td_errors, n); !s.ok()) {
      return Status::Error(s.message() + "; batch rejected");
    }
  }
  return Status::Ok();
}

void ReplayTable::CountRejectedBatch() {
  MutexLock lock(mutex_);
  ++rejected_batches_;
}

Status ReplayTable::Insert(const TransitionBatchView& batch, const float* abs_td_errors) {
  if (batch.count == 0) {
    return Status::Ok();
  }
  if (Status status = ValidateBatch(batch, abs_td_errors); !status.ok()) {
    CountRejectedBatch();
    return status;
  }
  {
    MutexLock lock(mutex_);
    InsertLocked(batch, abs_td_errors);
  }
  changed_.NotifyAll();
  return Status::Ok();
}

StatusOr<bool> ReplayTable::TryInsert(const TransitionBatchView& batch, const float* abs_td_errors,
                                      std::chrono::nanoseconds timeout) {
  if (batch.count == 0) {
    return true;
  }
  if (Status status = ValidateBatch(batch, abs_td_errors); !status.ok()) {
    CountRejectedBatch();
    return status;
  }
  {
    MutexLock lock(mutex_);
    const bool allowed = changed_.WaitFor(mutex_, timeout, [&]() REQUIRES(mutex_) {
      return closed_ || rate_limiter_.CanInsert(batch.count);
    });
    if (!allowed || closed_) {
      return false;
    }
    InsertLocked(batch, abs_td_errors);
  }
  changed_.NotifyAll();
  return true;
}

void ReplayTable::InsertLocked(const TransitionBatchView& batch, const float* abs_td_errors) {
  const std::size_t capacity = options_.capacity;
  const std::size_t state_dim = options_.state_dim;
  const std::size_t action_dim = options_.action_dim;
  const double default_priority = max_priority_;
  const double default_selector_priority = SelectorPriority(default_priority);
  // Counted first so that the limiter's size never goes below its deletes.
  rate_limiter_.Insert(batch.count);
  for (std::size_t i = 0; i < batch.count; ++i) {
    const std::size_t slot = next_key_ % capacity;
    if (size_ == capacity) {  // FIFO: the oldest item is the one in this slot
      selector_->Delete(slot);
      rate_limiter_.Delete(1);
      --size_;
      ++evictions_;
    }
    std::memcpy(&states_[slot * state_dim], batch.states + i * state_dim,
                state_dim * sizeof(float));
    std::memcpy(&actions_[slot * action_dim], batch.actions + i * action_dim,
                action_dim * sizeof(float));
    rewards_[slot] = batch.rewards[i];
    std::memcpy(&next_states_[slot * state_dim], batch.next_states + i * state_dim,
                state_dim * sizeof(float));
    terminals_[slot] = batch.terminals[i];

    double selector_priority = default_selector_priority;
    priorities_[slot] = default_priority;
    if (abs_td_errors != nullptr) {
      const double priority = static_cast<double>(abs_td_errors[i]) + options_.priority_eps;
      max_priority_ = std::max(max_priority_, priority);
      priorities_[slot] = priority;
      selector_priority = SelectorPriority(priority);
    }
    selector_->Insert(slot, selector_priority);
    ++next_key_;
    ++size_;
  }
}

Status ReplayTable::Sample(std::size_t batch_size, double beta, Rng& rng, SampledBatch* out) {
  AIRDROP_CHECK(out != nullptr);
  if (batch_size == 0) {
    return Status::Error("replay.Sample: batch_size must be > 0");
  }
  if (!(beta >= 0.0 && beta <= 1.0)) {
    return Status::Error("replay.Sample: beta must be in [0, 1], got " + ToString(beta));
  }
  {
    MutexLock lock(mutex_);
    if (size_ < batch_size) {
      return Status::OutOfRange("replay.Sample: cannot sample " + std::to_string(batch_size) +
                                " items from a table holding " + std::to_string(size_));
    }
    SampleLocked(batch_size, beta, rng, out);
  }
  changed_.NotifyAll();
  return Status::Ok();
}

StatusOr<bool> ReplayTable::TrySample(std::size_t batch_size, double beta, Rng& rng,
                                      SampledBatch* out, std::chrono::nanoseconds timeout) {
  AIRDROP_CHECK(out != nullptr);
  if (batch_size == 0) {
    return Status::Error("replay.TrySample: batch_size must be > 0");
  }
  if (!(beta >= 0.0 && beta <= 1.0)) {
    return Status::Error("replay.TrySample: beta must be in [0, 1], got " + ToString(beta));
  }
  {
    MutexLock lock(mutex_);
    const bool allowed = changed_.WaitFor(
        mutex_, timeout, [&]() REQUIRES(mutex_) { return closed_ || CanSampleLocked(batch_size); });
    if (!allowed || closed_) {
      return false;
    }
    SampleLocked(batch_size, beta, rng, out);
  }
  changed_.NotifyAll();
  return true;
}

bool ReplayTable::CanSampleLocked(std::size_t batch_size) const {
  return size_ >= batch_size && rate_limiter_.CanSample(batch_size);
}

void ReplayTable::SampleLocked(std::size_t batch_size, double beta, Rng& rng, SampledBatch* out) {
  const std::size_t state_dim = options_.state_dim;
  const std::size_t action_dim = options_.action_dim;
  const std::size_t capacity = options_.capacity;
  out->Resize(batch_size, state_dim, action_dim);
  if (sampled_slots_.size() < batch_size) {
    sampled_slots_.resize(batch_size);
  }
  const std::span<std::size_t> slots(sampled_slots_.data(), batch_size);
  selector_->Sample(rng, slots, std::span<double>(out->probabilities));

  // The rows are scattered over the whole table: fetch them all before
  // copying so that their cache misses overlap.
  for (const std::size_t slot : slots) {
    __builtin_prefetch(&states_[slot * state_dim]);
    __builtin_prefetch(&next_states_[slot * state_dim]);
    __builtin_prefetch(&actions_[slot * action_dim]);
    __builtin_prefetch(&rewards_[slot]);
    __builtin_prefetch(&terminals_[slot]);
  }

  // The items held have keys oldest .. next_key_ - 1, one per slot, starting
  // at oldest_slot and wrapping around.
  const std::uint64_t oldest = next_key_ - size_;
  const std::size_t oldest_slot = oldest % capacity;
  const double min_probability = selector_->MinProbability();
  for (std::size_t j = 0; j < batch_size; ++j) {
    const std::size_t slot = slots[j];
    out->keys[j] =
        oldest + (slot >= oldest_slot ? slot - oldest_slot : slot + capacity - oldest_slot);
    std::memcpy(&out->states[j * state_dim], &states_[slot * state_dim], state_dim * sizeof(float));
    std::memcpy(&out->actions[j * action_dim], &actions_[slot * action_dim],
                action_dim * sizeof(float));
    out->rewards[j] = rewards_[slot];
    std::memcpy(&out->next_states[j * state_dim], &next_states_[slot * state_dim],
                state_dim * sizeof(float));
    out->terminals[j] = terminals_[slot];
    // Eq. 31. min_probability <= P(j) (both are priority / the same total),
    // so every weight is <= 1.
    const double ratio = min_probability / out->probabilities[j];
    out->importance_weights[j] =
        static_cast<float>(beta == 0.0 ? 1.0 : (beta == 1.0 ? ratio : std::pow(ratio, beta)));
  }
  rate_limiter_.Sample(batch_size);
  samples_ += batch_size;
}

Status ReplayTable::UpdatePriorities(std::span<const std::uint64_t> keys,
                                     std::span<const float> abs_td_errors) {
  if (keys.size() != abs_td_errors.size()) {
    return Status::Error("replay.UpdatePriorities: " + std::to_string(keys.size()) + " keys but " +
                         std::to_string(abs_td_errors.size()) + " td errors");
  }
  AIRDROP_RETURN_IF_ERROR(CheckAbsTdErrors("replay.UpdatePriorities: ", "abs_td_errors",
                                           abs_td_errors.data(), abs_td_errors.size()));
  MutexLock lock(mutex_);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i] >= next_key_) {
      return Status::Error("replay.UpdatePriorities: keys[" + std::to_string(i) +
                           "] = " + std::to_string(keys[i]) + " was never inserted (next key is " +
                           std::to_string(next_key_) + "); nothing updated");
    }
  }
  const std::uint64_t oldest = next_key_ - size_;
  update_slots_.clear();
  update_priorities_.clear();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i] < oldest) {
      ++stale_updates_;
      continue;
    }
    const double priority = static_cast<double>(abs_td_errors[i]) + options_.priority_eps;
    max_priority_ = std::max(max_priority_, priority);
    const std::size_t slot = keys[i] % options_.capacity;
    priorities_[slot] = priority;
    update_slots_.push_back(slot);
    update_priorities_.push_back(SelectorPriority(priority));
  }
  selector_->UpdateMany(update_slots_, update_priorities_);
  return Status::Ok();
}

ReplayTableSnapshot ReplayTable::Snapshot() const {
  const std::size_t capacity = options_.capacity;
  const std::size_t state_dim = options_.state_dim;
  const std::size_t action_dim = options_.action_dim;
  ReplayTableSnapshot snapshot;
  snapshot.options = options_;
  // Sized for a full table before locking, and so written once, so that the
  // copies under the lock neither allocate nor take page faults (which
  // cost far more than the copies: ~1 ms against ~10 us for 10 000 items).
  snapshot.states.resize(capacity * state_dim);
  snapshot.actions.resize(capacity * action_dim);
  snapshot.rewards.resize(capacity);
  snapshot.next_states.resize(capacity * state_dim);
  snapshot.terminals.resize(capacity);
  snapshot.priorities.resize(capacity);
  std::vector<std::size_t> selector_slots;
  std::size_t count = 0;
  std::size_t first_slot = 0;
  {
    MutexLock lock(mutex_);
    count = size_;
    first_slot = (next_key_ - size_) % capacity;
    CopyFromRing(states_, first_slot, count, state_dim, &snapshot.states);
    CopyFromRing(actions_, first_slot, count, action_dim, &snapshot.actions);
    CopyFromRing(rewards_, first_slot, count, 1, &snapshot.rewards);
    CopyFromRing(next_states_, first_slot, count, state_dim, &snapshot.next_states);
    CopyFromRing(terminals_, first_slot, count, 1, &snapshot.terminals);
    CopyFromRing(priorities_, first_slot, count, 1, &snapshot.priorities);
    selector_slots = selector_->RestoreOrder();
    snapshot.next_key = next_key_;
    snapshot.samples = samples_;
    snapshot.evictions = evictions_;
    snapshot.rejected_batches = rejected_batches_;
    snapshot.stale_updates = stale_updates_;
    snapshot.max_priority = max_priority_;
    snapshot.rate_limiter = {.samples_per_insert = rate_limiter_.samples_per_insert(),
                             .min_size_to_sample = rate_limiter_.min_size_to_sample(),
                             .error_buffer = rate_limiter_.error_buffer(),
                             .inserts = rate_limiter_.inserts(),
                             .samples = rate_limiter_.samples(),
                             .deletes = rate_limiter_.deletes()};
  }
  snapshot.states.resize(count * state_dim);
  snapshot.actions.resize(count * action_dim);
  snapshot.rewards.resize(count);
  snapshot.next_states.resize(count * state_dim);
  snapshot.terminals.resize(count);
  snapshot.priorities.resize(count);
  const std::uint64_t first_key = snapshot.next_key - count;
  snapshot.keys.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    snapshot.keys[i] = first_key + i;
  }
  snapshot.selector_order.reserve(selector_slots.size());
  for (const std::size_t slot : selector_slots) {
    snapshot.selector_order.push_back((slot + capacity - first_slot) % capacity);
  }
  return snapshot;
}

Status ReplayTable::CheckRestorableLocked(const ReplayTableSnapshot& snapshot) const {
  if (next_key_ != 0 || samples_ != 0 || rejected_batches_ != 0) {
    return Status::FailedPrecondition("replay.Restore: the table must be fresh, but it has had " +
                                      std::to_string(next_key_) + " inserts, " +
                                      std::to_string(samples_) + " samples and " +
                                      std::to_string(rejected_batches_) + " rejected batches");
  }
  const RateLimiterSnapshot& limiter = snapshot.rate_limiter;
  if (limiter.samples_per_insert != rate_limiter_.samples_per_insert()) {
    return MismatchError("rate_limiter.samples_per_insert", ToString(limiter.samples_per_insert),
                         ToString(rate_limiter_.samples_per_insert()));
  }
  if (limiter.min_size_to_sample != rate_limiter_.min_size_to_sample()) {
    return MismatchError("rate_limiter.min_size_to_sample",
                         std::to_string(limiter.min_size_to_sample),
                         std::to_string(rate_limiter_.min_size_to_sample()));
  }
  if (limiter.error_buffer != rate_limiter_.error_buffer()) {
    return MismatchError("rate_limiter.error_buffer", ToString(limiter.error_buffer),
                         ToString(rate_limiter_.error_buffer()));
  }
  return Status::Ok();
}

Status ReplayTable::Restore(const ReplayTableSnapshot& snapshot) {
  AIRDROP_RETURN_IF_ERROR(ValidateSnapshot(snapshot).WithPrefix("replay.Restore: "));
  AIRDROP_RETURN_IF_ERROR(CheckSameOptions(snapshot.options, options_));
  const std::size_t capacity = options_.capacity;
  const std::size_t count = snapshot.size();
  const std::uint64_t first_key = snapshot.next_key - count;
  const std::size_t first_slot = first_key % capacity;
  {
    MutexLock lock(mutex_);
    AIRDROP_RETURN_IF_ERROR(CheckRestorableLocked(snapshot));
    WriteToRing(snapshot.states, first_slot, options_.state_dim, &states_);
    WriteToRing(snapshot.actions, first_slot, options_.action_dim, &actions_);
    WriteToRing(snapshot.rewards, first_slot, 1, &rewards_);
    WriteToRing(snapshot.next_states, first_slot, options_.state_dim, &next_states_);
    WriteToRing(snapshot.terminals, first_slot, 1, &terminals_);
    WriteToRing(snapshot.priorities, first_slot, 1, &priorities_);
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t position = snapshot.selector_order.empty() ? i : snapshot.selector_order[i];
      const std::size_t slot = (first_slot + position) % capacity;
      selector_->Insert(slot, SelectorPriority(snapshot.priorities[position]));
    }
    const RateLimiterSnapshot& limiter = snapshot.rate_limiter;
    AIRDROP_CHECK(
        rate_limiter_.RestoreCounts(limiter.inserts, limiter.samples, limiter.deletes).ok());
    next_key_ = snapshot.next_key;
    size_ = count;
    samples_ = snapshot.samples;
    evictions_ = snapshot.evictions;
    rejected_batches_ = snapshot.rejected_batches;
    stale_updates_ = snapshot.stale_updates;
    max_priority_ = snapshot.max_priority;
  }
  changed_.NotifyAll();
  return Status::Ok();
}

bool ReplayTable::WaitUntilCanInsert(std::size_t count, std::chrono::nanoseconds timeout) {
  MutexLock lock(mutex_);
  changed_.WaitFor(mutex_, timeout,
                   [&]() REQUIRES(mutex_) { return closed_ || rate_limiter_.CanInsert(count); });
  return !closed_ && rate_limiter_.CanInsert(count);
}

bool ReplayTable::WaitUntilCanSample(std::size_t batch_size, std::chrono::nanoseconds timeout) {
  MutexLock lock(mutex_);
  changed_.WaitFor(mutex_, timeout,
                   [&]() REQUIRES(mutex_) { return closed_ || CanSampleLocked(batch_size); });
  return !closed_ && CanSampleLocked(batch_size);
}

void ReplayTable::Close() {
  {
    MutexLock lock(mutex_);
    closed_ = true;
  }
  changed_.NotifyAll();
}

bool ReplayTable::closed() const {
  MutexLock lock(mutex_);
  return closed_;
}

std::size_t ReplayTable::size() const {
  MutexLock lock(mutex_);
  return size_;
}

std::uint64_t ReplayTable::inserts() const {
  MutexLock lock(mutex_);
  return next_key_;
}

std::uint64_t ReplayTable::samples() const {
  MutexLock lock(mutex_);
  return samples_;
}

std::uint64_t ReplayTable::evictions() const {
  MutexLock lock(mutex_);
  return evictions_;
}

std::uint64_t ReplayTable::rejected_batches() const {
  MutexLock lock(mutex_);
  return rejected_batches_;
}

std::uint64_t ReplayTable::stale_updates() const {
  MutexLock lock(mutex_);
  return stale_updates_;
}

double ReplayTable::max_priority() const {
  MutexLock lock(mutex_);
  return max_priority_;
}

RateLimiter ReplayTable::rate_limiter() const {
  MutexLock lock(mutex_);
  return rate_limiter_;
}

}  // namespace airdrop::replay
