#include "replay/batch_checks.h"

#include <algorithm>
#include <cmath>

namespace airdrop::replay {

namespace {

BatchCheck Fault(BatchFault fault, std::string key, std::string detail = {}) {
  return BatchCheck{fault, std::move(key), std::move(detail)};
}

BatchCheck CheckFinite(std::span<const float> values, const char* name) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return Fault(BatchFault::kNotFinite, std::string(name) + "[" + std::to_string(i) + "] is " +
                                               (std::isnan(values[i]) ? "nan" : "inf"));
    }
  }
  return {};
}

BatchCheck CheckStates(std::span<const float> values, const char* name, const BatchLimits& limits) {
  const size_t dim = limits.obs_lo.size();
  for (size_t i = 0; i < values.size(); ++i) {
    const size_t c = i % dim;
    if (values[i] < limits.obs_lo[c] || values[i] > limits.obs_hi[c]) {
      return Fault(BatchFault::kStateOutOfBounds, "state outside the observation bounds",
                   std::string(name) + " component " + std::to_string(c) + " = " +
                       std::to_string(values[i]) + " not in [" + std::to_string(limits.obs_lo[c]) +
                       ", " + std::to_string(limits.obs_hi[c]) + "]");
    }
  }
  return {};
}

}  // namespace

BatchCheck CheckBatchShape(const BatchContent& b, const BatchLimits& limits) {
  if (b.task != limits.task) {
    return Fault(BatchFault::kWrongTask, "unknown or wrong task " + std::to_string(b.task));
  }
  const size_t max_batch = limits.max_transitions;
  if (b.count > max_batch || b.rewards.size() > max_batch) {
    return Fault(BatchFault::kTooLarge, "batch larger than replay.max_batch_transitions",
                 std::to_string(std::max<size_t>(b.count, b.rewards.size())) + " > " +
                     std::to_string(max_batch) + " transitions");
  }
  const size_t state_dim = limits.state_dim;
  if (b.state_dim != state_dim) {
    return Fault(BatchFault::kWrongStateDim,
                 "state_dim " + std::to_string(b.state_dim) + " != " + std::to_string(state_dim));
  }
  const size_t n = b.count;
  if (n == 0) return Fault(BatchFault::kEmpty, "empty batch");
  if (b.states.size() != n * state_dim || b.next_states.size() != n * state_dim ||
      b.actions.size() != n || b.rewards.size() != n || b.terminals.size() != n) {
    return Fault(BatchFault::kArrayLengths,
                 "array lengths do not match count " + std::to_string(n));
  }
  if (!b.priorities.empty() && b.priorities.size() != n) {
    return Fault(BatchFault::kPrioritiesLength, "priorities length does not match count");
  }
  for (uint8_t t : b.terminals) {
    if (t > 1) return Fault(BatchFault::kTerminalFlag, "terminal flag not 0/1");
  }
  return {};
}

BatchCheck CheckBatchValues(const BatchContent& b) {
  for (BatchCheck c : {CheckFinite(b.states, "states"), CheckFinite(b.next_states, "next_states"),
                       CheckFinite(b.actions, "actions"), CheckFinite(b.rewards, "rewards")}) {
    if (!c.ok()) return c;
  }
  for (size_t i = 0; i < b.priorities.size(); ++i) {
    if (!std::isfinite(b.priorities[i]) || b.priorities[i] < 0) {
      return Fault(BatchFault::kBadPriority,
                   "priorities[" + std::to_string(i) + "] is not a finite non-negative value");
    }
  }
  return {};
}

BatchCheck CheckBatchBounds(const BatchContent& b, const BatchLimits& limits) {
  if (BatchCheck c = CheckStates(b.states, "states", limits); !c.ok()) return c;
  if (BatchCheck c = CheckStates(b.next_states, "next_states", limits); !c.ok()) return c;
  for (float a : b.actions) {
    if (a < -1.0f || a > 1.0f) {
      return Fault(BatchFault::kActionOutOfBounds, "action outside [-1, 1]", std::to_string(a));
    }
  }
  for (float r : b.rewards) {
    if (r < limits.reward_lo || r > limits.reward_hi) {
      return Fault(BatchFault::kRewardOutOfBounds,
                   "reward outside the bound of the reward configuration",
                   std::to_string(r) + " not in [" + std::to_string(limits.reward_lo) + ", " +
                       std::to_string(limits.reward_hi) + "]");
    }
  }
  return {};
}

BatchCheck CheckBatchContent(const BatchContent& batch, const BatchLimits& limits) {
  BatchCheck c = CheckBatchValues(batch);
  return c.ok() ? CheckBatchBounds(batch, limits) : c;
}

uint64_t TransitionsClaimed(const BatchContent& batch, const BatchCheck& shape) {
  return shape.ok() ? batch.count : std::min<uint64_t>(batch.count, batch.rewards.size());
}

}  // namespace airdrop::replay
