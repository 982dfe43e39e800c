// The protobuf form of a replay table checkpoint: conversions between
// ReplayTableSnapshot (replay/table_snapshot.h) and model::ReplayTableState
// (common/proto/replay_state.proto), the message the replay service writes
// to and reads from a checkpoint file.
//
// Kept out of the core library (airdrop_replay knows nothing of protobuf);
// part of airdrop_replay_config. Free functions without shared state: safe
// to call concurrently on distinct arguments.
#pragma once

#include <cstdint>

#include "common/base/status.h"
#include "common/proto/replay_state.pb.h"
#include "replay/table_snapshot.h"

namespace airdrop::replay {

// The format_version ToProto writes and FromProto accepts.
inline constexpr std::uint32_t kReplayStateFormatVersion = 1;

// Overwrites *out with the whole snapshot. Bulk copies only.
void ToProto(const ReplayTableSnapshot& snapshot, model::ReplayTableState* out);

// Reads a snapshot back. Fails, with a Status naming the field, if
// format_version is not kReplayStateFormatVersion, a field is missing, an
// array's length does not match the item count (keys) and dimensions, or
// the snapshot breaks an invariant of ValidateSnapshot (NaN priority,
// non-consecutive keys, ...). The code is kFailedPrecondition for another
// format_version, kDataLoss for the rest (the state was damaged).
StatusOr<ReplayTableSnapshot> FromProto(const model::ReplayTableState& state);

}  // namespace airdrop::replay
