// The replay's checks of a transition batch's content, before anything of it
// is stored: its shape (task, size, dimensions, array lengths, flags), its
// values (finite, non-negative priorities) and its bounds (what the task can
// produce: observations within their bounds, actions in [-1, 1], rewards
// within the bound of the reward configuration). A batch that fails any is
// rejected whole.
//
// Each failure has a code (BatchFault) and a report key: the fault's text,
// with the value that names it where the reports have always carried it
// ("unknown or wrong task 7", "state_dim 3 != 4", "states[2] is nan"); the
// numbers that vary from batch to batch go in the detail after the key, so
// that rejections group by key.
//
// Thread-safety: plain functions over plain values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace airdrop::replay {

// What the replay accepts (from the run's configuration and the task's
// value bounds, common/sim/uav_env.h ValueBounds).
struct BatchLimits {
  uint32_t task = 0;                    // config.proto Task
  size_t max_transitions = 0;           // replay.max_batch_transitions
  size_t state_dim = 0;                 // the task's observation size
  std::vector<float> obs_lo, obs_hi;    // per observation component
  double reward_lo = 0, reward_hi = 0;  // one transition's reward
};

// A batch as it came from the wire: what it claims and what it carries.
struct BatchContent {
  uint32_t task = 0;
  uint64_t count = 0;  // transitions claimed
  uint32_t state_dim = 0;
  std::span<const float> states, actions, rewards, next_states, priorities;
  std::span<const uint8_t> terminals;
};

enum class BatchFault {
  kNone,
  // Shape.
  kWrongTask,
  kTooLarge,
  kWrongStateDim,
  kEmpty,
  kArrayLengths,
  kPrioritiesLength,
  kTerminalFlag,
  // Values.
  kNotFinite,
  kBadPriority,
  // Bounds.
  kStateOutOfBounds,
  kActionOutOfBounds,
  kRewardOutOfBounds,
};

// The outcome of a check: ok, or the fault, its report key and detail.
struct BatchCheck {
  BatchFault fault = BatchFault::kNone;
  std::string key;     // groups rejections in the reports
  std::string detail;  // the varying numbers; empty for most faults

  bool ok() const { return fault == BatchFault::kNone; }
  // "key: detail" (or the key alone): for logs and the status note.
  std::string message() const { return detail.empty() ? key : key + ": " + detail; }
};

// Task, size, dimensions, array lengths, priorities' length, 0/1 terminals.
BatchCheck CheckBatchShape(const BatchContent& batch, const BatchLimits& limits);
// Every value finite, every priority finite and non-negative. Assumes the
// shape is valid.
BatchCheck CheckBatchValues(const BatchContent& batch);
// Observations, actions and rewards within what the task can produce.
// Assumes the shape is valid.
BatchCheck CheckBatchBounds(const BatchContent& batch, const BatchLimits& limits);
// Values, then bounds: everything checked after the shape.
BatchCheck CheckBatchContent(const BatchContent& batch, const BatchLimits& limits);

// The transitions a batch accounts for in its stream: its count if its
// shape is valid, else no more than it carries (a malformed batch cannot
// claim to have advanced its stream further than that).
uint64_t TransitionsClaimed(const BatchContent& batch, const BatchCheck& shape);

}  // namespace airdrop::replay
