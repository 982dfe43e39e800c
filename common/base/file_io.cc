#include "common/base/file_io.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>

namespace airdrop {

namespace {

// What a caller can do about an OS error: a missing file (start afresh), a
// full disk (free space), no access (fix permissions), a device that lost
// data; anything else is unexpected.
StatusCode CodeOfErrno(int error) {
  switch (error) {
    case ENOENT:
      return StatusCode::kNotFound;
    case EACCES:
    case EPERM:
    case EROFS:
      return StatusCode::kPermissionDenied;
    case ENOSPC:
    case EDQUOT:
    case EFBIG:
    case ENOMEM:
    case EMFILE:
    case ENFILE:
      return StatusCode::kResourceExhausted;
    case EIO:
      return StatusCode::kDataLoss;
    case ENOTDIR:
    case EISDIR:
      return StatusCode::kFailedPrecondition;
    default:
      return StatusCode::kInternal;
  }
}

Status OsError(const std::string& what, const std::string& path, int error) {
  return Status::FromCode(CodeOfErrno(error),
                          "cannot " + what + " " + path + ": " + std::strerror(error));
}

// Writes all of `bytes`; returns 0 or the errno of the failed write.
int WriteAll(int fd, std::string_view bytes, size_t* written) {
  *written = 0;
  while (*written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + *written, bytes.size() - *written);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      return errno;
    }
    if (n == 0) {
      return EIO;
    }
    *written += static_cast<size_t>(n);
  }
  return 0;
}

std::string FolderOf(const std::string& path) {
  const std::string parent = std::filesystem::path(path).parent_path().string();
  return parent.empty() ? "." : parent;
}

// Makes a rename in `folder` durable.
int SyncFolder(const std::string& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    return errno;
  }
  const int error = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return error;
}

}  // namespace

Status WriteFileAtomic(const std::string& path, std::string_view bytes,
                       const std::string& previous_path) {
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    return OsError("write", path, errno);
  }
  size_t written = 0;
  int error = WriteAll(fd, bytes, &written);
  if (error == 0 && ::fsync(fd) != 0) {
    error = errno;
  }
  if (::close(fd) != 0 && error == 0) {
    error = errno;
  }
  if (error != 0) {
    ::unlink(temporary.c_str());
    return OsError("write", path, error);
  }
  bool rotated = false;
  if (!previous_path.empty()) {
    if (::rename(path.c_str(), previous_path.c_str()) == 0) {
      rotated = true;
    } else if (errno != ENOENT) {
      error = errno;
      ::unlink(temporary.c_str());
      return Status::FromCode(CodeOfErrno(error), "cannot rename " + path + " to " + previous_path +
                                                      ": " + std::strerror(error));
    }
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    error = errno;
    ::unlink(temporary.c_str());
    if (rotated) {
      ::rename(previous_path.c_str(), path.c_str());  // best effort: put the old one back
    }
    return OsError("write", path, error);
  }
  if (const int sync_error = SyncFolder(FolderOf(path)); sync_error != 0) {
    return OsError("sync the folder of", path, sync_error);
  }
  return Status::Ok();
}

Status ReadFile(const std::string& path, std::string* bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return OsError("read", path, errno);
  }
  std::string data;
  struct stat info {};
  if (::fstat(fd, &info) == 0 && info.st_size > 0) {
    data.reserve(static_cast<size_t>(info.st_size));
  }
  char chunk[64 * 1024];
  while (true) {
    const ssize_t n = ::read(fd, chunk, sizeof(chunk));
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      const int error = errno;
      ::close(fd);
      return OsError("read", path, error);
    }
    if (n == 0) {
      break;
    }
    data.append(chunk, static_cast<size_t>(n));
  }
  ::close(fd);
  *bytes = std::move(data);
  return Status::Ok();
}

bool FileExists(const std::string& path) {
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0;
}

AppendFile::AppendFile(int fd, std::string path, uint64_t written)
    : fd_(fd), path_(std::move(path)), written_(written) {}

StatusOr<AppendFile> AppendFile::Create(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    return OsError("write", path, errno);
  }
  return AppendFile(fd, path, 0);
}

StatusOr<AppendFile> AppendFile::OpenAfter(const std::string& path, uint64_t keep_bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) {
    return OsError("open", path, errno);
  }
  struct stat info {};
  if (::fstat(fd, &info) != 0) {
    const int error = errno;
    ::close(fd);
    return OsError("open", path, error);
  }
  if (static_cast<uint64_t>(info.st_size) < keep_bytes) {
    ::close(fd);
    return Status::DataLoss("cannot keep " + std::to_string(keep_bytes) + " bytes of " + path +
                            ": it holds only " + std::to_string(info.st_size));
  }
  if (static_cast<uint64_t>(info.st_size) > keep_bytes &&
      ::ftruncate(fd, static_cast<off_t>(keep_bytes)) != 0) {
    const int error = errno;
    ::close(fd);
    return OsError("truncate", path, error);
  }
  return AppendFile(fd, path, keep_bytes);
}

AppendFile::AppendFile(AppendFile&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      path_(std::move(other.path_)),
      buffer_(std::move(other.buffer_)),
      written_(other.written_),
      flush_threshold_(other.flush_threshold_) {}

AppendFile& AppendFile::operator=(AppendFile&& other) noexcept {
  if (this != &other) {
    Close();
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    buffer_ = std::move(other.buffer_);
    written_ = other.written_;
    flush_threshold_ = other.flush_threshold_;
  }
  return *this;
}

AppendFile::~AppendFile() { Close(); }

void AppendFile::Close() {
  if (fd_ < 0) {
    return;
  }
  if (Status s = Flush(); !s.ok()) {
    spdlog::warn("{} (lines lost at close)", s.message());
  }
  ::close(fd_);
  fd_ = -1;
}

Status AppendFile::Append(std::string_view lines) {
  AIRDROP_CHECK(!lines.empty() && lines.back() == '\n');
  buffer_.append(lines);
  if (buffer_.size() >= flush_threshold_) {
    return Flush();
  }
  return Status::Ok();
}

Status AppendFile::Flush() {
  if (buffer_.empty()) {
    return Status::Ok();
  }
  if (fd_ < 0) {
    return Status::FailedPrecondition("cannot write " + path_ + ": the file is not open");
  }
  size_t written = 0;
  const int error = WriteAll(fd_, buffer_, &written);
  if (error != 0) {
    std::string message = "cannot write " + path_ + ": " + std::strerror(error);
    if (written > 0 && ::ftruncate(fd_, static_cast<off_t>(written_)) != 0) {
      message += std::string(" (and cannot cut it back to its last complete line: ") +
                 std::strerror(errno) + ")";
    }
    return Status::FromCode(CodeOfErrno(error), message);
  }
  written_ += buffer_.size();
  buffer_.clear();
  return Status::Ok();
}

Status AppendFile::Sync() {
  AIRDROP_RETURN_IF_ERROR(Flush());
  if (fd_ >= 0 && ::fsync(fd_) != 0) {
    return OsError("sync", path_, errno);
  }
  return Status::Ok();
}

}  // namespace airdrop
