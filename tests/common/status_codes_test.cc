// The codes of the errors where their kind matters to a caller: file I/O
// (common/base/file_io.h), checkpoint files (common/runtime/checkpoint_file.h)
// and process summaries (common/runtime/process_summary.h). The messages are
// tested next to each function; here, that a missing file is kNotFound, a
// damaged one kDataLoss, a foreign or too-new one kFailedPrecondition and a
// full disk kResourceExhausted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "common/base/file_io.h"
#include "common/base/status.h"
#include "common/proto/model.pb.h"
#include "common/runtime/checkpoint_file.h"
#include "common/runtime/process_summary.h"
#include "tests/common/tmpfs_mount.h"

namespace airdrop {
namespace {

namespace fs = std::filesystem;

class StatusCodesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "status_codes_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = dir_ + "/checkpoint.pb";
  }
  void TearDown() override { fs::remove_all(dir_); }

  void Overwrite(const std::string& path, const std::string& bytes) {
    ASSERT_TRUE(WriteFileAtomic(path, bytes).ok());
  }
  std::string Bytes(const std::string& path) {
    std::string bytes;
    EXPECT_TRUE(ReadFile(path, &bytes).ok());
    return bytes;
  }
  model::PolicyProto Payload() {
    model::PolicyProto p;
    p.set_note("payload");
    for (int i = 0; i < 500; ++i) p.mutable_actor()->add_layers()->add_weights(0.5f);
    return p;
  }
  void WriteGood() { ASSERT_TRUE(WriteCheckpoint(path_, "learner", Payload()).ok()); }
  // The code of reading path_ as a "learner" PolicyProto.
  StatusCode ReadCode() {
    model::PolicyProto out;
    const Status s = ReadCheckpoint(path_, "learner", &out);
    EXPECT_FALSE(s.ok());
    return s.code();
  }

  std::string dir_, path_;
};

TEST_F(StatusCodesTest, ReadingAMissingFileIsNotFound) {
  std::string bytes;
  const Status s = ReadFile(dir_ + "/missing", &bytes);
  EXPECT_EQ(s.code(), StatusCode::kNotFound) << s.message();
  EXPECT_TRUE(s.IsNotFound());
}

TEST_F(StatusCodesTest, WritingIntoAMissingFolderIsNotFound) {
  const Status s = WriteFileAtomic(dir_ + "/no/such/folder/file", "x");
  EXPECT_EQ(s.code(), StatusCode::kNotFound) << s.message();
}

TEST_F(StatusCodesTest, ReadingAFolderIsAFailedPrecondition) {
  std::string bytes;
  const Status s = ReadFile(dir_, &bytes);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << s.message();
}

TEST_F(StatusCodesTest, AFullDeviceIsResourceExhausted) {
  auto file = AppendFile::Create("/dev/full");
  ASSERT_TRUE(file.ok()) << file.status().message();
  ASSERT_TRUE(file->Append("a,b\n").ok());
  const Status s = file->Flush();
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted) << s.message();
}

TEST_F(StatusCodesTest, AFullDiskUnderACheckpointIsResourceExhausted) {
  testing::TmpfsMount disk;
  if (const std::string why = disk.Mount(dir_ + "/disk", 64 * 1024); !why.empty()) {
    GTEST_SKIP() << why;
  }
  disk.Fill();
  const Status s = WriteCheckpoint(disk.dir() + "/checkpoint.pb", "learner", Payload());
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted) << s.message();
}

TEST_F(StatusCodesTest, KeepingMoreThanAFileHoldsIsDataLoss) {
  Overwrite(dir_ + "/log.csv", "a,b\n");
  const auto file = AppendFile::OpenAfter(dir_ + "/log.csv", 100);
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.status().code(), StatusCode::kDataLoss) << file.status().message();
}

TEST_F(StatusCodesTest, FlushingAFileThatIsNotOpenIsAFailedPrecondition) {
  AppendFile closed;
  ASSERT_TRUE(closed.Append("a,b\n").ok());  // buffered: below the flush threshold
  EXPECT_EQ(closed.Flush().code(), StatusCode::kFailedPrecondition);
}

TEST_F(StatusCodesTest, AMissingCheckpointIsNotFound) {
  EXPECT_EQ(ReadCode(), StatusCode::kNotFound);
}

TEST_F(StatusCodesTest, AnEmptyCheckpointIsDataLoss) {
  Overwrite(path_, "");
  EXPECT_EQ(ReadCode(), StatusCode::kDataLoss);
}

TEST_F(StatusCodesTest, ATruncatedCheckpointIsDataLoss) {
  WriteGood();
  const std::string bytes = Bytes(path_);
  for (const size_t size : {bytes.size() / 2, bytes.size() - 1, size_t{3}}) {
    Overwrite(path_, bytes.substr(0, size));
    EXPECT_EQ(ReadCode(), StatusCode::kDataLoss) << size;
  }
}

TEST_F(StatusCodesTest, AFlippedBitInACheckpointIsDataLoss) {
  WriteGood();
  std::string bytes = Bytes(path_);
  bytes[bytes.size() / 2] ^= 0x01;
  Overwrite(path_, bytes);
  EXPECT_EQ(ReadCode(), StatusCode::kDataLoss);
}

TEST_F(StatusCodesTest, AForeignFileIsAFailedPrecondition) {
  Overwrite(path_, "episode,actor,steps\n0,0,12\n");
  EXPECT_EQ(ReadCode(), StatusCode::kFailedPrecondition);
}

TEST_F(StatusCodesTest, ACheckpointOfAnotherKindIsAFailedPrecondition) {
  ASSERT_TRUE(WriteCheckpoint(path_, "replay", Payload()).ok());
  EXPECT_EQ(ReadCode(), StatusCode::kFailedPrecondition);
}

TEST_F(StatusCodesTest, ANewerCheckpointFormatIsAFailedPrecondition) {
  WriteGood();
  model::CheckpointFile envelope;
  ASSERT_TRUE(envelope.ParseFromString(Bytes(path_)));
  envelope.set_format_version(kCheckpointFormatVersion + 1);
  Overwrite(path_, envelope.SerializeAsString());
  EXPECT_EQ(ReadCode(), StatusCode::kFailedPrecondition);
}

TEST_F(StatusCodesTest, NoCheckpointAtAllIsNotFound) {
  model::PolicyProto out;
  const auto used = ReadNewestCheckpoint(path_, "learner", &out);
  ASSERT_FALSE(used.ok());
  EXPECT_EQ(used.status().code(), StatusCode::kNotFound) << used.status().message();
}

TEST_F(StatusCodesTest, ADamagedNewestCheckpointWithNoPreviousIsDataLoss) {
  Overwrite(path_, "");
  model::PolicyProto out;
  const auto used = ReadNewestCheckpoint(path_, "learner", &out);
  ASSERT_FALSE(used.ok());
  EXPECT_EQ(used.status().code(), StatusCode::kDataLoss) << used.status().message();
}

TEST_F(StatusCodesTest, AMissingNewestCheckpointTakesThePreviousOnesCode) {
  Overwrite(PreviousCheckpointPath(path_), "");
  model::PolicyProto out;
  const auto used = ReadNewestCheckpoint(path_, "learner", &out);
  ASSERT_FALSE(used.ok());
  EXPECT_EQ(used.status().code(), StatusCode::kDataLoss) << used.status().message();
}

TEST_F(StatusCodesTest, AMissingSummaryIsNotFoundAndAnUnparsableOneDataLoss) {
  const auto missing = ReadSummaryJson(dir_ + "/replay.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound) << missing.status().message();
  Overwrite(dir_ + "/replay.json", "{\"process\": ");
  const auto damaged = ReadSummaryJson(dir_ + "/replay.json");
  ASSERT_FALSE(damaged.ok());
  EXPECT_EQ(damaged.status().code(), StatusCode::kDataLoss) << damaged.status().message();
  EXPECT_EQ(damaged.status().message().rfind(dir_ + "/replay.json: ", 0), 0U);
}

}  // namespace
}  // namespace airdrop
