// The checkpoint envelope (common/runtime/checkpoint_file.h): round trip, rotation,
// and a clear error for every way a file can be unusable, with the
// fallback to checkpoint.pb.prev.
#include "common/runtime/checkpoint_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "common/base/file_io.h"
#include "common/proto/model.pb.h"
#include "tests/common/tmpfs_mount.h"

namespace airdrop {
namespace {

namespace fs = std::filesystem;

// A payload of a few kilobytes, so the middle of the file is payload.
model::PolicyProto Payload(const std::string& note) {
  model::PolicyProto p;
  p.set_task(1);
  p.set_version(42);
  p.set_note(note);
  model::LayerProto* layer = p.mutable_actor()->add_layers();
  for (int i = 0; i < 1000; ++i) {
    layer->add_weights(0.001f * static_cast<float>(i));
  }
  return p;
}

class CheckpointFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "checkpoint_file_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = dir_ + "/checkpoint.pb";
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Bytes(const std::string& path) {
    std::string bytes;
    EXPECT_TRUE(ReadFile(path, &bytes).ok());
    return bytes;
  }
  void Overwrite(const std::string& path, const std::string& bytes) {
    ASSERT_TRUE(WriteFileAtomic(path, bytes).ok());
  }
  // The error reading path_ as a "learner" PolicyProto; the payload must
  // stay untouched.
  std::string ReadError() {
    model::PolicyProto out = Payload("untouched");
    const Status s = ReadCheckpoint(path_, "learner", &out);
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(out.note(), "untouched");
    return s.message();
  }

  std::string dir_, path_;
};

TEST(Crc32c, MatchesTheStandardCheckValue) {
  EXPECT_EQ(Crc32c("123456789"), 0xE3069283U);
  EXPECT_EQ(Crc32c(""), 0U);
}

TEST_F(CheckpointFileTest, RoundTripsThePayload) {
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("a")).ok());
  model::PolicyProto out;
  ASSERT_TRUE(ReadCheckpoint(path_, "learner", &out).ok());
  EXPECT_EQ(out.SerializeAsString(), Payload("a").SerializeAsString());
  model::CheckpointFile envelope;
  ASSERT_TRUE(envelope.ParseFromString(Bytes(path_)));
  EXPECT_EQ(envelope.magic(), kCheckpointMagic);
  EXPECT_EQ(envelope.format_version(), kCheckpointFormatVersion);
  EXPECT_EQ(envelope.kind(), "learner");
  EXPECT_EQ(envelope.payload_type(), "airdrop.model.PolicyProto");
  EXPECT_GT(envelope.created_unix_s(), 1700000000);
}

TEST_F(CheckpointFileTest, MissingFileIsReportedAsMissing) {
  EXPECT_EQ(ReadError(), "cannot read " + path_ + ": No such file or directory");
}

TEST_F(CheckpointFileTest, EmptyFileIsReportedAsEmpty) {
  Overwrite(path_, "");
  EXPECT_EQ(ReadError(), path_ + " is empty (0 bytes)");
}

TEST_F(CheckpointFileTest, TruncatedFileIsReportedAsTruncated) {
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("a")).ok());
  const std::string bytes = Bytes(path_);
  for (const size_t size : {bytes.size() / 2, bytes.size() - 1, size_t{3}}) {
    Overwrite(path_, bytes.substr(0, size));
    const std::string error = ReadError();
    EXPECT_NE(error.find(path_ + " is truncated"), std::string::npos) << size << ": " << error;
  }
}

TEST_F(CheckpointFileTest, FlippedByteIsAChecksumMismatch) {
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("a")).ok());
  std::string bytes = Bytes(path_);
  bytes[bytes.size() / 2] ^= 0x01;
  Overwrite(path_, bytes);
  const std::string error = ReadError();
  EXPECT_NE(error.find(path_ + " is corrupt: payload checksum mismatch"), std::string::npos)
      << error;
}

TEST_F(CheckpointFileTest, ForeignFileHasTheWrongMagic) {
  Overwrite(path_, "episode,actor,steps\n0,0,12\n");
  EXPECT_EQ(ReadError(), path_ + " is not an airdrop checkpoint (bad magic)");
}

TEST_F(CheckpointFileTest, AnotherKindIsRejected) {
  ASSERT_TRUE(WriteCheckpoint(path_, "replay", Payload("a")).ok());
  EXPECT_EQ(ReadError(), path_ + " holds a \"replay\" checkpoint, expected \"learner\"");
}

TEST_F(CheckpointFileTest, AnotherPayloadTypeIsRejected) {
  model::MlpProto other;
  other.set_input_dim(2);
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", other).ok());
  EXPECT_EQ(ReadError(),
            path_ + " holds a airdrop.model.MlpProto, expected airdrop.model.PolicyProto");
}

TEST_F(CheckpointFileTest, NewerFormatVersionIsRejected) {
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("a")).ok());
  model::CheckpointFile envelope;
  ASSERT_TRUE(envelope.ParseFromString(Bytes(path_)));
  envelope.set_format_version(kCheckpointFormatVersion + 1);
  Overwrite(path_, envelope.SerializeAsString());
  const std::string error = ReadError();
  EXPECT_NE(error.find(path_ + " has format version 2, newer than 1"), std::string::npos) << error;
}

TEST_F(CheckpointFileTest, WritingRotatesTheValidCheckpointToPrev) {
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("first")).ok());
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("second")).ok());
  model::PolicyProto out;
  ASSERT_TRUE(ReadCheckpoint(path_, "learner", &out).ok());
  EXPECT_EQ(out.note(), "second");
  ASSERT_TRUE(ReadCheckpoint(PreviousCheckpointPath(path_), "learner", &out).ok());
  EXPECT_EQ(out.note(), "first");
}

TEST_F(CheckpointFileTest, ACorruptCheckpointIsNotRotatedOverAGoodPrev) {
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("first")).ok());
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("second")).ok());
  Overwrite(path_, "garbage");
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("third")).ok());
  model::PolicyProto out;
  ASSERT_TRUE(ReadCheckpoint(PreviousCheckpointPath(path_), "learner", &out).ok());
  EXPECT_EQ(out.note(), "first");
}

TEST_F(CheckpointFileTest, AFailedWriteOnAFullDiskKeepsBothCheckpoints) {
  testing::TmpfsMount disk;
  if (const std::string why = disk.Mount(dir_ + "/disk", 64 * 1024); !why.empty()) {
    GTEST_SKIP() << why;
  }
  const std::string path = disk.dir() + "/checkpoint.pb";
  ASSERT_TRUE(WriteCheckpoint(path, "learner", Payload("first")).ok());
  ASSERT_TRUE(WriteCheckpoint(path, "learner", Payload("second")).ok());
  disk.Fill();
  const Status s = WriteCheckpoint(path, "learner", Payload("third"));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "cannot write " + path + ": No space left on device");
  model::PolicyProto out;
  ASSERT_TRUE(ReadCheckpoint(path, "learner", &out).ok());
  EXPECT_EQ(out.note(), "second");
  ASSERT_TRUE(ReadCheckpoint(path + ".prev", "learner", &out).ok());
  EXPECT_EQ(out.note(), "first");
}

TEST_F(CheckpointFileTest, ReadNewestFallsBackToPrevWhenTheNewestIsCorrupt) {
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("first")).ok());
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("second")).ok());
  std::string bytes = Bytes(path_);
  bytes[bytes.size() / 2] ^= 0x40;
  Overwrite(path_, bytes);
  model::PolicyProto out;
  auto used = ReadNewestCheckpoint(path_, "learner", &out);
  ASSERT_TRUE(used.ok()) << used.status().message();
  EXPECT_EQ(*used, path_ + ".prev");
  EXPECT_EQ(out.note(), "first");
}

TEST_F(CheckpointFileTest, ReadNewestFallsBackToPrevWhenTheNewestIsMissing) {
  // A crash between the two renames of a rotation.
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("first")).ok());
  fs::rename(path_, path_ + ".prev");
  model::PolicyProto out;
  auto used = ReadNewestCheckpoint(path_, "learner", &out);
  ASSERT_TRUE(used.ok()) << used.status().message();
  EXPECT_EQ(*used, path_ + ".prev");
}

TEST_F(CheckpointFileTest, ReadNewestPrefersTheNewest) {
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("first")).ok());
  ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload("second")).ok());
  model::PolicyProto out;
  auto used = ReadNewestCheckpoint(path_, "learner", &out);
  ASSERT_TRUE(used.ok());
  EXPECT_EQ(*used, path_);
  EXPECT_EQ(out.note(), "second");
}

TEST_F(CheckpointFileTest, ReadNewestNamesBothFilesWhenNeitherIsUsable) {
  Overwrite(path_, "garbage");
  model::PolicyProto out;
  auto used = ReadNewestCheckpoint(path_, "learner", &out);
  ASSERT_FALSE(used.ok());
  const std::string& error = used.status().message();
  EXPECT_NE(error.find(path_ + " is not an airdrop checkpoint"), std::string::npos) << error;
  EXPECT_NE(error.find("cannot read " + path_ + ".prev: No such file"), std::string::npos) << error;
}

}  // namespace
}  // namespace airdrop
