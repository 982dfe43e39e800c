// Limits of the run configuration that components outside common/config also
// enforce on their own plain option structs (the replay table's
// ReplayTableOptions), or that come from elsewhere (the wire bounds of
// idl/airdrop.idl). Config validation (common/config/config_validate.h) and those
// components read them from here, so that a value one accepts the other
// accepts too. Header-only constants without dependencies: the replay core
// includes it without linking the configuration code.
#pragma once

namespace airdrop::limits {

// replay.alpha: P(i) = p_i^alpha / sum_k p_k^alpha (Eq. 27). 0 is uniform
// replay, 1 fully proportional; above 1 over-sharpens the priorities, which
// PER (Schaul et al.) does not define and the table does not accept.
inline constexpr double kReplayAlphaMin = 0.0;
inline constexpr double kReplayAlphaMax = 1.0;

// Transitions in one message: MAX_BATCH of idl/airdrop.idl. Bounds
// replay.max_batch_transitions and replay.batch_size (a sample batch).
inline constexpr int kMaxWireBatch = 4096;

// Units in one hidden layer of agent.actor_hidden / agent.critic_hidden.
inline constexpr int kMaxHiddenUnits = 4096;

// The actor as the learner broadcasts it (ActorWeights of idl/airdrop.idl):
// at most MAX_LAYERS layer sizes (input, hidden..., output), so at most
// MAX_LAYERS - 2 hidden layers, and MAX_PARAMS parameters.
inline constexpr int kMaxActorLayerSizes = 16;
inline constexpr int kMaxActorHiddenLayers = kMaxActorLayerSizes - 2;
inline constexpr long long kMaxActorParams = 1048576;

}  // namespace airdrop::limits
