#include "replay/table_checkpoint.h"

#include <string>
#include <utility>

namespace airdrop::replay {
namespace {

// A state of the current format with a field missing, of the wrong length
// or breaking an invariant was damaged after ToProto wrote it whole.
Status Missing(const char* field) {
  return Status::DataLoss(std::string("replay checkpoint: ") + field + " is missing");
}

// Every field but the arrays (which may be empty) must be present: a missing
// counter read as 0 would resume a different table.
Status CheckPresent(const model::ReplayTableState& state) {
  const model::ReplayTableOptionsProto& o = state.options();
  const model::RateLimiterStateProto& r = state.rate_limiter();
  const std::pair<bool, const char*> fields[] = {
      {state.has_options(), "options"},
      {o.has_capacity(), "options.capacity"},
      {o.has_state_dim(), "options.state_dim"},
      {o.has_action_dim(), "options.action_dim"},
      {o.has_alpha(), "options.alpha"},
      {o.has_priority_eps(), "options.priority_eps"},
      {state.has_next_key(), "next_key"},
      {state.has_samples(), "samples"},
      {state.has_evictions(), "evictions"},
      {state.has_rejected_batches(), "rejected_batches"},
      {state.has_stale_updates(), "stale_updates"},
      {state.has_max_priority(), "max_priority"},
      {state.has_rate_limiter(), "rate_limiter"},
      {r.has_samples_per_insert(), "rate_limiter.samples_per_insert"},
      {r.has_min_size_to_sample(), "rate_limiter.min_size_to_sample"},
      {r.has_error_buffer(), "rate_limiter.error_buffer"},
      {r.has_inserts(), "rate_limiter.inserts"},
      {r.has_samples(), "rate_limiter.samples"},
      {r.has_deletes(), "rate_limiter.deletes"},
  };
  for (const auto& [present, name] : fields) {
    if (!present) {
      return Missing(name);
    }
  }
  return Status::Ok();
}

Status LengthError(const char* field, std::size_t got, std::size_t want, const char* why) {
  return Status::DataLoss(std::string("replay checkpoint: ") + field + " holds " +
                          std::to_string(got) + " values, expected " + std::to_string(want) + " (" +
                          why + ")");
}

Status CheckLengths(const model::ReplayTableState& state) {
  const std::size_t n = static_cast<std::size_t>(state.keys_size());
  const std::size_t state_dim = state.options().state_dim();
  const std::size_t action_dim = state.options().action_dim();
  const auto length = [](const auto& field) { return static_cast<std::size_t>(field.size()); };
  if (length(state.states()) != n * state_dim) {
    return LengthError("states", length(state.states()), n * state_dim, "keys x state_dim");
  }
  if (length(state.actions()) != n * action_dim) {
    return LengthError("actions", length(state.actions()), n * action_dim, "keys x action_dim");
  }
  if (length(state.rewards()) != n) {
    return LengthError("rewards", length(state.rewards()), n, "one per key");
  }
  if (length(state.next_states()) != n * state_dim) {
    return LengthError("next_states", length(state.next_states()), n * state_dim,
                       "keys x state_dim");
  }
  if (state.terminals().size() != n) {
    return LengthError("terminals", state.terminals().size(), n, "one byte per key");
  }
  if (length(state.priorities()) != n) {
    return LengthError("priorities", length(state.priorities()), n, "one per key");
  }
  if (state.selector_order_size() != 0 && length(state.selector_order()) != n) {
    return LengthError("selector_order", length(state.selector_order()), n, "empty or one per key");
  }
  return Status::Ok();
}

template <typename T, typename Field>
std::vector<T> ToVector(const Field& field) {
  return std::vector<T>(field.begin(), field.end());
}

}  // namespace

void ToProto(const ReplayTableSnapshot& snapshot, model::ReplayTableState* out) {
  out->Clear();
  out->set_format_version(kReplayStateFormatVersion);
  model::ReplayTableOptionsProto* options = out->mutable_options();
  options->set_capacity(snapshot.options.capacity);
  options->set_state_dim(snapshot.options.state_dim);
  options->set_action_dim(snapshot.options.action_dim);
  options->set_alpha(snapshot.options.alpha);
  options->set_priority_eps(snapshot.options.priority_eps);

  out->mutable_keys()->Add(snapshot.keys.begin(), snapshot.keys.end());
  out->mutable_states()->Add(snapshot.states.begin(), snapshot.states.end());
  out->mutable_actions()->Add(snapshot.actions.begin(), snapshot.actions.end());
  out->mutable_rewards()->Add(snapshot.rewards.begin(), snapshot.rewards.end());
  out->mutable_next_states()->Add(snapshot.next_states.begin(), snapshot.next_states.end());
  out->mutable_terminals()->assign(snapshot.terminals.begin(), snapshot.terminals.end());
  out->mutable_priorities()->Add(snapshot.priorities.begin(), snapshot.priorities.end());
  out->mutable_selector_order()->Add(snapshot.selector_order.begin(),
                                     snapshot.selector_order.end());

  out->set_next_key(snapshot.next_key);
  out->set_samples(snapshot.samples);
  out->set_evictions(snapshot.evictions);
  out->set_rejected_batches(snapshot.rejected_batches);
  out->set_stale_updates(snapshot.stale_updates);
  out->set_max_priority(snapshot.max_priority);

  const RateLimiterSnapshot& limiter = snapshot.rate_limiter;
  model::RateLimiterStateProto* r = out->mutable_rate_limiter();
  r->set_samples_per_insert(limiter.samples_per_insert);
  r->set_min_size_to_sample(limiter.min_size_to_sample);
  r->set_error_buffer(limiter.error_buffer);
  r->set_inserts(limiter.inserts);
  r->set_samples(limiter.samples);
  r->set_deletes(limiter.deletes);
}

StatusOr<ReplayTableSnapshot> FromProto(const model::ReplayTableState& state) {
  if (!state.has_format_version()) {
    return Missing("format_version");
  }
  if (state.format_version() != kReplayStateFormatVersion) {
    return Status::FailedPrecondition(
        "replay checkpoint: format_version is " + std::to_string(state.format_version()) +
        ", this build reads " + std::to_string(kReplayStateFormatVersion));
  }
  AIRDROP_RETURN_IF_ERROR(CheckPresent(state));
  AIRDROP_RETURN_IF_ERROR(CheckLengths(state));
  ReplayTableSnapshot snapshot;
  const model::ReplayTableOptionsProto& o = state.options();
  snapshot.options = {.capacity = o.capacity(),
                      .state_dim = o.state_dim(),
                      .action_dim = o.action_dim(),
                      .alpha = o.alpha(),
                      .priority_eps = o.priority_eps()};
  snapshot.keys = ToVector<std::uint64_t>(state.keys());
  snapshot.states = ToVector<float>(state.states());
  snapshot.actions = ToVector<float>(state.actions());
  snapshot.rewards = ToVector<float>(state.rewards());
  snapshot.next_states = ToVector<float>(state.next_states());
  snapshot.terminals = ToVector<std::uint8_t>(state.terminals());
  snapshot.priorities = ToVector<double>(state.priorities());
  snapshot.selector_order = ToVector<std::uint64_t>(state.selector_order());
  snapshot.next_key = state.next_key();
  snapshot.samples = state.samples();
  snapshot.evictions = state.evictions();
  snapshot.rejected_batches = state.rejected_batches();
  snapshot.stale_updates = state.stale_updates();
  snapshot.max_priority = state.max_priority();
  const model::RateLimiterStateProto& r = state.rate_limiter();
  snapshot.rate_limiter = {.samples_per_insert = r.samples_per_insert(),
                           .min_size_to_sample = r.min_size_to_sample(),
                           .error_buffer = r.error_buffer(),
                           .inserts = r.inserts(),
                           .samples = r.samples(),
                           .deletes = r.deletes()};
  if (Status status = ValidateSnapshot(snapshot); !status.ok()) {
    return Status::DataLoss("replay checkpoint: " + status.message());
  }
  return snapshot;
}

}  // namespace airdrop::replay
