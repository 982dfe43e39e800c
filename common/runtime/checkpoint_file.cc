#include "common/runtime/checkpoint_file.h"

#include <spdlog/spdlog.h>

#include <array>
#include <cstdio>
#include <ctime>
#include <memory>

#include "common/base/file_io.h"
#include "common/proto/model.pb.h"

namespace airdrop {

namespace {

constexpr std::array<uint32_t, 256> MakeCrc32cTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t crc = i;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 1U) ? (crc >> 1) ^ 0x82F63B78U : crc >> 1;
    }
    table[i] = crc;
  }
  return table;
}

constexpr std::array<uint32_t, 256> kCrc32cTable = MakeCrc32cTable();

std::string Hex(uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof(text), "0x%08x", value);
  return text;
}

// The first bytes of every checkpoint: the tag of field 1 (fixed32) and the
// magic, little endian (protobuf writes fields in number order).
std::string MagicPrefix() {
  std::string prefix(1, '\x0D');
  for (int i = 0; i < 4; ++i) {
    prefix.push_back(static_cast<char>((kCheckpointMagic >> (8 * i)) & 0xFFU));
  }
  return prefix;
}

// Reads and checks the envelope of `path`, everything but the payload parse.
Status ReadEnvelope(const std::string& path, std::string_view kind, const std::string& type,
                    model::CheckpointFile* envelope) {
  std::string bytes;
  AIRDROP_RETURN_IF_ERROR(ReadFile(path, &bytes));
  if (bytes.empty()) {
    return Status::DataLoss(path + " is empty (0 bytes)");
  }
  const std::string prefix = MagicPrefix();
  const size_t compared = std::min(bytes.size(), prefix.size());
  if (bytes.compare(0, compared, prefix, 0, compared) != 0) {
    return Status::FailedPrecondition(path + " is not an airdrop checkpoint (bad magic)");
  }
  const std::string size = " (" + std::to_string(bytes.size()) + " bytes)";
  if (!envelope->ParseFromString(bytes)) {
    return Status::DataLoss(path + " is truncated or corrupt: it does not parse" + size);
  }
  if (!envelope->has_payload() || !envelope->has_payload_crc32c() ||
      !envelope->has_created_unix_s()) {
    return Status::DataLoss(path + " is truncated: fields are missing" + size);
  }
  if (envelope->format_version() == 0) {
    return Status::DataLoss(path + " is corrupt: no format version");
  }
  if (envelope->format_version() > kCheckpointFormatVersion) {
    return Status::FailedPrecondition(path + " has format version " +
                                      std::to_string(envelope->format_version()) + ", newer than " +
                                      std::to_string(kCheckpointFormatVersion) +
                                      " that this program reads (written by a newer airdrop?)");
  }
  const uint32_t computed = Crc32c(envelope->payload());
  if (computed != envelope->payload_crc32c()) {
    return Status::DataLoss(path + " is corrupt: payload checksum mismatch (stored " +
                            Hex(envelope->payload_crc32c()) + ", computed " + Hex(computed) + ")");
  }
  if (envelope->kind() != kind) {
    return Status::FailedPrecondition(path + " holds a \"" + envelope->kind() +
                                      "\" checkpoint, expected \"" + std::string(kind) + "\"");
  }
  if (envelope->payload_type() != type) {
    return Status::FailedPrecondition(path + " holds a " + envelope->payload_type() +
                                      ", expected " + type);
  }
  return Status::Ok();
}

}  // namespace

Status WriteBinaryProto(const std::string& path, const google::protobuf::Message& message,
                        const std::string& previous_path) {
  std::string bytes;
  if (!message.SerializeToString(&bytes)) {
    return Status::Error("cannot serialise the " + message.GetTypeName() + " for " + path);
  }
  return WriteFileAtomic(path, bytes, previous_path);
}

Status ReadBinaryProto(const std::string& path, google::protobuf::Message* message) {
  std::string bytes;
  if (Status s = ReadFile(path, &bytes); !s.ok()) {
    return s;
  }
  if (!message->ParseFromString(bytes)) {
    return Status::Error(path + " is not a valid " + message->GetTypeName());
  }
  return Status::Ok();
}

uint32_t Crc32c(std::string_view bytes) {
  uint32_t crc = 0xFFFFFFFFU;
  for (const char c : bytes) {
    crc = kCrc32cTable[(crc ^ static_cast<unsigned char>(c)) & 0xFFU] ^ (crc >> 8);
  }
  return ~crc;
}

std::string PreviousCheckpointPath(const std::string& path) { return path + ".prev"; }

Status WriteCheckpoint(const std::string& path, std::string_view kind,
                       const google::protobuf::Message& payload) {
  model::CheckpointFile envelope;
  envelope.set_magic(kCheckpointMagic);
  envelope.set_format_version(kCheckpointFormatVersion);
  envelope.set_kind(std::string(kind));
  envelope.set_payload_type(payload.GetTypeName());
  if (!payload.SerializeToString(envelope.mutable_payload())) {
    return Status::Internal("cannot serialise the " + payload.GetTypeName() + " for " + path);
  }
  envelope.set_payload_crc32c(Crc32c(envelope.payload()));
  envelope.set_created_unix_s(static_cast<int64_t>(std::time(nullptr)));
  // Rotate only a valid checkpoint: an unusable `path` must not push out a
  // good `path.prev`.
  std::string previous;
  if (FileExists(path)) {
    model::CheckpointFile current;
    const Status valid = ReadEnvelope(path, kind, payload.GetTypeName(), &current);
    if (valid.ok()) {
      previous = PreviousCheckpointPath(path);
    } else {
      spdlog::warn("replacing an unusable checkpoint: {}", valid.message());
    }
  }
  return WriteBinaryProto(path, envelope, previous);
}

Status ReadCheckpoint(const std::string& path, std::string_view kind,
                      google::protobuf::Message* payload) {
  model::CheckpointFile envelope;
  AIRDROP_RETURN_IF_ERROR(ReadEnvelope(path, kind, payload->GetTypeName(), &envelope));
  std::unique_ptr<google::protobuf::Message> parsed(payload->New());
  if (!parsed->ParseFromString(envelope.payload())) {
    return Status::DataLoss(path + " is corrupt: its payload does not parse as a " +
                            payload->GetTypeName());
  }
  payload->CopyFrom(*parsed);
  return Status::Ok();
}

StatusOr<std::string> ReadNewestCheckpoint(const std::string& path, std::string_view kind,
                                           google::protobuf::Message* payload) {
  const Status newest = ReadCheckpoint(path, kind, payload);
  if (newest.ok()) {
    return path;
  }
  const std::string previous = PreviousCheckpointPath(path);
  const Status older = ReadCheckpoint(previous, kind, payload);
  if (older.ok()) {
    spdlog::warn("{}; using the previous checkpoint {}", newest.message(), previous);
    return previous;
  }
  // Both missing is a fresh start (kNotFound); otherwise the newest file's
  // own failure, when it has one, says what went wrong.
  const StatusCode code = newest.IsNotFound() ? older.code() : newest.code();
  return Status::FromCode(code,
                          "no usable checkpoint: " + newest.message() + "; " + older.message());
}

}  // namespace airdrop
