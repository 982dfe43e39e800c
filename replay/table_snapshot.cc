#include "replay/table_snapshot.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace airdrop::replay {
namespace {

std::string ToString(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

std::string ToString(std::uint64_t value) { return std::to_string(value); }

Status LengthError(const char* field, std::size_t got, std::size_t want, const char* why) {
  return Status::Error(std::string("snapshot.") + field + " holds " + ToString(got) +
                       " values, expected " + ToString(want) + " (" + why + ")");
}

Status CheckLengths(const ReplayTableSnapshot& s) {
  const std::size_t n = s.size();
  const std::size_t state_dim = s.options.state_dim;
  const std::size_t action_dim = s.options.action_dim;
  if (s.states.size() != n * state_dim) {
    return LengthError("states", s.states.size(), n * state_dim, "items x state_dim");
  }
  if (s.actions.size() != n * action_dim) {
    return LengthError("actions", s.actions.size(), n * action_dim, "items x action_dim");
  }
  if (s.rewards.size() != n) {
    return LengthError("rewards", s.rewards.size(), n, "one per item");
  }
  if (s.next_states.size() != n * state_dim) {
    return LengthError("next_states", s.next_states.size(), n * state_dim, "items x state_dim");
  }
  if (s.terminals.size() != n) {
    return LengthError("terminals", s.terminals.size(), n, "one per item");
  }
  if (s.priorities.size() != n) {
    return LengthError("priorities", s.priorities.size(), n, "one per item");
  }
  if (!s.selector_order.empty() && s.selector_order.size() != n) {
    return LengthError("selector_order", s.selector_order.size(), n, "empty or one per item");
  }
  return Status::Ok();
}

Status CheckOptions(const ReplayTableSnapshot& s) {
  const ReplayTableOptions& o = s.options;
  if (o.capacity < 1) {
    return Status::Error("snapshot.options.capacity must be > 0, got 0");
  }
  if (o.state_dim < 1) {
    return Status::Error("snapshot.options.state_dim must be > 0, got 0");
  }
  if (o.action_dim < 1) {
    return Status::Error("snapshot.options.action_dim must be > 0, got 0");
  }
  if (!(o.alpha >= 0.0 && o.alpha <= 1.0)) {
    return Status::Error("snapshot.options.alpha must be in [0, 1], got " + ToString(o.alpha));
  }
  if (!(std::isfinite(o.priority_eps) && o.priority_eps > 0.0)) {
    return Status::Error("snapshot.options.priority_eps must be finite and > 0, got " +
                         ToString(o.priority_eps));
  }
  return Status::Ok();
}

Status CheckCounters(const ReplayTableSnapshot& s) {
  const std::uint64_t n = s.size();
  if (n > s.options.capacity) {
    return Status::Error("snapshot holds " + ToString(n) + " items, more than its capacity " +
                         ToString(static_cast<std::uint64_t>(s.options.capacity)));
  }
  if (s.next_key < n) {
    return Status::Error("snapshot.next_key (" + ToString(s.next_key) + ") is below the " +
                         ToString(n) + " items held");
  }
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t expected = s.next_key - n + i;
    if (s.keys[i] != expected) {
      return Status::Error(
          "snapshot.keys[" + ToString(i) + "] is " + ToString(s.keys[i]) + ", expected " +
          ToString(expected) +
          " (keys must be consecutive, ending at next_key - 1 = " + ToString(s.next_key - 1) + ")");
    }
  }
  if (s.evictions != s.next_key - n) {
    return Status::Error("snapshot.evictions is " + ToString(s.evictions) +
                         ", expected next_key - items = " + ToString(s.next_key - n));
  }
  if (s.evictions > 0 && n != s.options.capacity) {
    return Status::Error("snapshot has " + ToString(s.evictions) + " evictions but holds " +
                         ToString(n) + " items, fewer than its capacity");
  }
  if (!(std::isfinite(s.max_priority) && s.max_priority >= 1.0)) {
    return Status::Error("snapshot.max_priority must be finite and >= 1, got " +
                         ToString(s.max_priority));
  }
  return Status::Ok();
}

Status CheckFinite(const char* field, const std::vector<float>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return Status::Error(std::string("snapshot.") + field + "[" + ToString(i) +
                           "] is not finite: " + ToString(values[i]));
    }
  }
  return Status::Ok();
}

Status CheckItems(const ReplayTableSnapshot& s) {
  AIRDROP_RETURN_IF_ERROR(CheckFinite("states", s.states));
  AIRDROP_RETURN_IF_ERROR(CheckFinite("actions", s.actions));
  AIRDROP_RETURN_IF_ERROR(CheckFinite("rewards", s.rewards));
  AIRDROP_RETURN_IF_ERROR(CheckFinite("next_states", s.next_states));
  for (std::size_t i = 0; i < s.terminals.size(); ++i) {
    if (s.terminals[i] > 1) {
      return Status::Error("snapshot.terminals[" + ToString(i) + "] must be 0 or 1, got " +
                           ToString(static_cast<std::uint64_t>(s.terminals[i])));
    }
  }
  const double eps = s.options.priority_eps;
  for (std::size_t i = 0; i < s.priorities.size(); ++i) {
    const double p = s.priorities[i];
    if (!(std::isfinite(p) && p >= eps)) {
      return Status::Error("snapshot.priorities[" + ToString(i) +
                           "] must be finite and >= priority_eps (" + ToString(eps) + "), got " +
                           ToString(p));
    }
    if (p > s.max_priority) {
      return Status::Error("snapshot.priorities[" + ToString(i) + "] (" + ToString(p) +
                           ") exceeds max_priority (" + ToString(s.max_priority) + ")");
    }
  }
  return Status::Ok();
}

Status CheckSelectorOrder(const ReplayTableSnapshot& s) {
  std::vector<bool> seen(s.selector_order.size(), false);
  for (std::size_t i = 0; i < s.selector_order.size(); ++i) {
    const std::uint64_t position = s.selector_order[i];
    if (position >= seen.size() || seen[position]) {
      return Status::Error("snapshot.selector_order[" + ToString(i) + "] = " + ToString(position) +
                           " is out of range or repeated (it must be a " +
                           "permutation of 0 .. items - 1)");
    }
    seen[position] = true;
  }
  return Status::Ok();
}

Status CheckRateLimiter(const ReplayTableSnapshot& s) {
  const RateLimiterSnapshot& r = s.rate_limiter;
  if (!(std::isfinite(r.samples_per_insert) && r.samples_per_insert > 0.0)) {
    return Status::Error("snapshot.rate_limiter.samples_per_insert must be finite and > 0, got " +
                         ToString(r.samples_per_insert));
  }
  if (r.inserts != s.next_key) {
    return Status::Error("snapshot.rate_limiter.inserts is " + ToString(r.inserts) +
                         ", expected next_key = " + ToString(s.next_key));
  }
  if (r.deletes != s.evictions) {
    return Status::Error("snapshot.rate_limiter.deletes is " + ToString(r.deletes) +
                         ", expected evictions = " + ToString(s.evictions));
  }
  if (r.samples != s.samples) {
    return Status::Error("snapshot.rate_limiter.samples is " + ToString(r.samples) +
                         ", expected samples = " + ToString(s.samples));
  }
  return Status::Ok();
}

}  // namespace

Status ValidateSnapshot(const ReplayTableSnapshot& snapshot) {
  // Options and lengths first: the later checks index the arrays by them.
  using Check = Status (*)(const ReplayTableSnapshot&);
  for (const Check check : {&CheckOptions, &CheckLengths, &CheckCounters, &CheckItems,
                            &CheckSelectorOrder, &CheckRateLimiter}) {
    AIRDROP_RETURN_IF_ERROR(check(snapshot));
  }
  return Status::Ok();
}

}  // namespace airdrop::replay
