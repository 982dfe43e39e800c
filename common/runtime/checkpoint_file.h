// Protobuf messages in binary files: plain (policy.pb), or as versioned,
// checksummed checkpoints. A checkpoint is a protobuf
// payload inside a CheckpointFile envelope (common/proto/model.proto) that
// records its kind ("learner", "trainer", "replay", ...), the format version
// and a CRC-32C of the payload, so a missing, truncated, bit-flipped, foreign
// or too-new file is reported as such instead of being half-loaded.
//
// Writing keeps one previous generation: the current valid `path` becomes
// `path.prev` only once the new file is fully on disk, so at every instant at
// least one complete checkpoint exists. ReadNewestCheckpoint falls back to
// `path.prev` when `path` is unusable (a crash between the two renames, a
// corrupt file).
//
// Thread-safety: free functions; concurrent calls on the same path race.
#pragma once

#include <google/protobuf/message.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "common/base/status.h"

namespace airdrop {

inline constexpr uint32_t kCheckpointMagic = 0x4B434441;  // "ADCK" in the file (little endian)
inline constexpr uint32_t kCheckpointFormatVersion = 1;

// Serialises `message` and writes it to `path` atomically
// (common/base/file_io.h WriteFileAtomic, which also says what
// `previous_path` does). Fails naming `path`.
Status WriteBinaryProto(const std::string& path, const google::protobuf::Message& message,
                        const std::string& previous_path = "");
// Reads `path` into *message. Fails naming the file if it cannot be read or
// does not parse as a message of that type.
Status ReadBinaryProto(const std::string& path, google::protobuf::Message* message);

// CRC-32C (Castagnoli polynomial, reflected), as in iSCSI and LevelDB.
uint32_t Crc32c(std::string_view bytes);

// `path` + ".prev".
std::string PreviousCheckpointPath(const std::string& path);

// Serialises `payload` into an envelope of `kind` and writes it to `path`
// atomically (common/base/file_io.h), after rotating a valid existing `path` to
// `path.prev` (an invalid one is simply replaced, keeping `path.prev`).
// Fails, leaving both files as they were, on any write error (with the code
// of the OS error, e.g. kResourceExhausted for a full disk).
Status WriteCheckpoint(const std::string& path, std::string_view kind,
                       const google::protobuf::Message& payload);

// Reads `path` into *payload, which is left unchanged on failure. Fails with
// a message naming the file and the reason, and a code saying its kind:
// missing (kNotFound) or otherwise unreadable (file_io's OS error codes);
// empty, truncated, checksum mismatch (a flipped bit) or a payload that does
// not parse (kDataLoss); not a checkpoint (wrong magic), a newer format
// version, a different kind or payload type (kFailedPrecondition: intact,
// but not a file this call can use).
Status ReadCheckpoint(const std::string& path, std::string_view kind,
                      google::protobuf::Message* payload);

// ReadCheckpoint on `path`, else (logging why with spdlog::warn) on
// `path.prev`. Returns the file used; fails naming both if neither is usable,
// with kNotFound if neither exists, else the code of the newest file that
// does.
StatusOr<std::string> ReadNewestCheckpoint(const std::string& path, std::string_view kind,
                                           google::protobuf::Message* payload);

}  // namespace airdrop
