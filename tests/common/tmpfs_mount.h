// Test helper: a small tmpfs mounted on a fresh folder, to make a disk fill
// up for real (only as root; otherwise Mount says why, for GTEST_SKIP). The
// destructor unmounts it and removes the folder.
#pragma once

#include <fcntl.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

namespace airdrop::testing {

class TmpfsMount {
 public:
  TmpfsMount() = default;
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;
  ~TmpfsMount() { Unmount(); }

  // Mounts a tmpfs of `bytes` on `dir` (created). Returns "" on success, or
  // why it cannot (not root, mount refused).
  std::string Mount(const std::string& dir, size_t bytes) {
    if (::geteuid() != 0) {
      return "needs root to mount a tmpfs";
    }
    std::filesystem::create_directories(dir);
    const std::string options = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) != 0) {
      return std::string("cannot mount a tmpfs: ") + std::strerror(errno);
    }
    dir_ = dir;
    return "";
  }

  void Unmount() {
    if (!dir_.empty()) {
      ::umount2(dir_.c_str(), MNT_DETACH);
      std::error_code ec;
      std::filesystem::remove_all(dir_, ec);
      dir_.clear();
    }
  }

  // Writes dir/filler until the file system is full (to the last byte).
  void Fill() const {
    const std::string path = dir_ + "/filler";
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd < 0) {
      return;
    }
    char block[4096] = {};
    while (::write(fd, block, sizeof(block)) > 0) {
    }
    while (::write(fd, block, 1) > 0) {
    }
    ::close(fd);
  }

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
};

}  // namespace airdrop::testing
