// Checked, atomic file writes (common/base/file_io.h): the old file survives a
// failed write, temporaries are cleaned up, errors name the file and the OS
// error, and an append-only log never ends in a partial row.
#include "common/base/file_io.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "tests/common/tmpfs_mount.h"

namespace airdrop {
namespace {

namespace fs = std::filesystem;

class FileIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "file_io_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    mount_.Unmount();
    fs::permissions(dir_, fs::perms::owner_all);
    fs::remove_all(dir_);
  }

  std::string Read(const std::string& path) {
    std::string bytes;
    EXPECT_TRUE(ReadFile(path, &bytes).ok()) << path;
    return bytes;
  }
  // Files in `dir` whose name holds ".tmp.".
  static int Temporaries(const std::string& dir) {
    int n = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
      n += entry.path().filename().string().find(".tmp.") != std::string::npos ? 1 : 0;
    }
    return n;
  }

  std::string dir_;
  testing::TmpfsMount mount_;
};

TEST_F(FileIoTest, AtomicWriteReplacesTheFileAndLeavesNoTemporary) {
  const std::string path = dir_ + "/a.txt";
  ASSERT_TRUE(WriteFileAtomic(path, "old").ok());
  ASSERT_TRUE(WriteFileAtomic(path, "new content").ok());
  EXPECT_EQ(Read(path), "new content");
  EXPECT_EQ(Temporaries(dir_), 0);
}

TEST_F(FileIoTest, AtomicWriteCanKeepThePreviousVersion) {
  const std::string path = dir_ + "/a.txt";
  ASSERT_TRUE(WriteFileAtomic(path, "first", path + ".prev").ok());
  EXPECT_FALSE(FileExists(path + ".prev"));  // nothing to keep yet
  ASSERT_TRUE(WriteFileAtomic(path, "second", path + ".prev").ok());
  EXPECT_EQ(Read(path), "second");
  EXPECT_EQ(Read(path + ".prev"), "first");
}

TEST_F(FileIoTest, AtomicWriteIntoAMissingFolderNamesTheFileAndTheError) {
  const std::string path = dir_ + "/missing/a.txt";
  const Status s = WriteFileAtomic(path, "x");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "cannot write " + path + ": No such file or directory");
}

TEST_F(FileIoTest, FailedRenameRemovesTheTemporaryAndKeepsTheTarget) {
  // A non-empty folder where the file should go: the rename must fail.
  const std::string path = dir_ + "/target";
  fs::create_directories(path + "/inside");
  const Status s = WriteFileAtomic(path, "x");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("cannot write " + path + ": "), std::string::npos) << s.message();
  EXPECT_TRUE(fs::is_directory(path + "/inside"));
  EXPECT_EQ(Temporaries(dir_), 0);
}

TEST_F(FileIoTest, FailedWriteInAReadOnlyFolderLeavesTheOldFile) {
  if (::geteuid() == 0) {
    GTEST_SKIP() << "root ignores folder permissions (the tmpfs test covers this as root)";
  }
  const std::string path = dir_ + "/a.txt";
  ASSERT_TRUE(WriteFileAtomic(path, "old").ok());
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
  const Status s = WriteFileAtomic(path, "new");
  fs::permissions(dir_, fs::perms::owner_all);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "cannot write " + path + ": Permission denied");
  EXPECT_EQ(Read(path), "old");
}

TEST_F(FileIoTest, FailedWriteOnAFullDiskLeavesTheOldFile) {
  const std::string disk = dir_ + "/disk";
  if (const std::string why = mount_.Mount(disk, 64 * 1024); !why.empty()) {
    GTEST_SKIP() << why;
  }
  const std::string path = disk + "/policy.pb";
  ASSERT_TRUE(WriteFileAtomic(path, "old policy").ok());
  mount_.Fill();
  const Status s = WriteFileAtomic(path, std::string(32 * 1024, 'x'));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "cannot write " + path + ": No space left on device");
  EXPECT_EQ(Read(path), "old policy");
  EXPECT_EQ(Temporaries(disk), 0);
}

TEST_F(FileIoTest, ReadFileOfAMissingFileNamesIt) {
  std::string bytes = "unchanged";
  const Status s = ReadFile(dir_ + "/nothing", &bytes);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "cannot read " + dir_ + "/nothing: No such file or directory");
  EXPECT_EQ(bytes, "unchanged");
}

TEST_F(FileIoTest, AppendFileBuffersUntilFlush) {
  const std::string path = dir_ + "/log.csv";
  auto file = AppendFile::Create(path);
  ASSERT_TRUE(file.ok()) << file.status().message();
  ASSERT_TRUE(file->Append("a,b\n").ok());
  ASSERT_TRUE(file->Append("1,2\n3,4\n").ok());
  EXPECT_EQ(Read(path), "");
  EXPECT_EQ(file->buffered_bytes(), 12u);
  ASSERT_TRUE(file->Flush().ok());
  EXPECT_EQ(Read(path), "a,b\n1,2\n3,4\n");
  EXPECT_EQ(file->written_bytes(), 12u);
  ASSERT_TRUE(file->Append("5,6\n").ok());
  ASSERT_TRUE(file->Sync().ok());
  EXPECT_EQ(Read(path), "a,b\n1,2\n3,4\n5,6\n");
}

TEST_F(FileIoTest, AppendFileFlushesAtTheThresholdAndAtClose) {
  const std::string path = dir_ + "/log.csv";
  {
    auto file = AppendFile::Create(path);
    ASSERT_TRUE(file.ok());
    file->set_flush_threshold(8);
    ASSERT_TRUE(file->Append("1234\n").ok());
    EXPECT_EQ(Read(path), "");
    ASSERT_TRUE(file->Append("5678\n").ok());
    EXPECT_EQ(Read(path), "1234\n5678\n");
    ASSERT_TRUE(file->Append("9\n").ok());
  }
  EXPECT_EQ(Read(path), "1234\n5678\n9\n");
}

TEST_F(FileIoTest, OpenAfterKeepsThePrefixAndAppendsAfterIt) {
  const std::string path = dir_ + "/log.csv";
  ASSERT_TRUE(WriteFileAtomic(path, "h\n0\n1\n2\npartial").ok());
  auto file = AppendFile::OpenAfter(path, 6);  // "h\n0\n1\n"
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_EQ(Read(path), "h\n0\n1\n");
  ASSERT_TRUE(file->Append("2'\n").ok());
  ASSERT_TRUE(file->Flush().ok());
  EXPECT_EQ(Read(path), "h\n0\n1\n2'\n");
  EXPECT_FALSE(AppendFile::OpenAfter(path, 100).ok());
  EXPECT_FALSE(AppendFile::OpenAfter(dir_ + "/missing.csv", 0).ok());
}

TEST_F(FileIoTest, AppendFileReportsAFullDeviceByName) {
  auto file = AppendFile::Create("/dev/full");
  ASSERT_TRUE(file.ok()) << file.status().message();
  ASSERT_TRUE(file->Append("row\n").ok());
  const Status s = file->Flush();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "cannot write /dev/full: No space left on device");
  EXPECT_EQ(file->buffered_bytes(), 4u);  // kept for a later attempt
}

TEST_F(FileIoTest, AppendFileOnAFullDiskNeverLeavesAPartialRow) {
  const std::string disk = dir_ + "/disk";
  if (const std::string why = mount_.Mount(disk, 64 * 1024); !why.empty()) {
    GTEST_SKIP() << why;
  }
  const std::string path = disk + "/metrics.csv";
  auto file = AppendFile::Create(path);
  ASSERT_TRUE(file.ok());
  file->set_flush_threshold(1000);  // flushes of 1001 bytes: most end mid-way at the limit
  const std::string row = "0123456789,0123456789,0123456789,0123456789,012345678\n";  // 55
  Status failure;
  for (int i = 0; i < 100000 && failure.ok(); ++i) {
    failure = file->Append(row);
  }
  ASSERT_FALSE(failure.ok()) << "the disk never filled";
  EXPECT_EQ(failure.message(), "cannot write " + path + ": No space left on device");
  const std::string content = Read(path);
  EXPECT_EQ(content.size(), file->written_bytes());
  ASSERT_FALSE(content.empty());
  EXPECT_EQ(content.size() % row.size(), 0u);
  EXPECT_EQ(content.back(), '\n');
}

}  // namespace
}  // namespace airdrop
