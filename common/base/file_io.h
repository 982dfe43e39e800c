// Checked file writes that never leave a half-written file where a valid one
// is expected: whole files are replaced atomically (write a temporary, fsync,
// rename), and append-only logs (CSV) are cut back to their last complete
// line when a write fails. Every error names the file and the OS error, e.g.
// "cannot write runs/x/policy.pb: No space left on device".
//
// Thread-safety: the free functions are safe to call concurrently on
// different paths. An AppendFile is used by one thread at a time.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "common/base/status.h"

namespace airdrop {

// Replaces `path` with `bytes`: writes `path.tmp.<pid>` in the same folder,
// checks every write, fsyncs it, renames it over `path` and fsyncs the
// folder. With a non-empty `previous_path`, an existing `path` is first
// renamed to `previous_path` (after the new data is safely on disk), so a
// crash leaves either the old or the new file, never neither. On failure the
// temporary is removed, `path` is left as it was, and the Status names
// `path` and the OS error.
Status WriteFileAtomic(const std::string& path, std::string_view bytes,
                       const std::string& previous_path = "");

// Reads the whole file into *bytes. Fails naming the file and the OS error.
Status ReadFile(const std::string& path, std::string* bytes);

bool FileExists(const std::string& path);

// An append-only text file of complete lines (a CSV log), buffered in memory
// and written with checked writes. Append only buffers (cheap: no system
// call until the buffer passes flush_threshold); Flush writes the buffer,
// Sync also fsyncs. If a write fails (e.g. a full disk), the file is
// truncated back to the end of its last complete write, so it never ends in
// a partial row; the unwritten lines stay buffered for a later Flush, and
// the error names the file and the OS error.
class AppendFile {
 public:
  static constexpr size_t kDefaultFlushThreshold = size_t{64} * 1024;

  AppendFile() = default;
  // Creates `path`, or empties an existing one.
  static StatusOr<AppendFile> Create(const std::string& path);
  // Opens an existing `path` to append after its first `keep_bytes` bytes,
  // truncating whatever follows. Fails if the file is missing or shorter.
  static StatusOr<AppendFile> OpenAfter(const std::string& path, uint64_t keep_bytes);

  AppendFile(AppendFile&& other) noexcept;
  AppendFile& operator=(AppendFile&& other) noexcept;
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  // Flushes what is buffered (a failure is logged, and leaves no partial
  // line) and closes the file.
  ~AppendFile();

  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }
  // Bytes in the file (written, not merely buffered).
  uint64_t written_bytes() const { return written_; }
  size_t buffered_bytes() const { return buffer_.size(); }
  void set_flush_threshold(size_t bytes) { flush_threshold_ = bytes; }

  // Buffers `lines`: one or more complete lines, so it must end in '\n'
  // (AIRDROP_CHECK). Flushes when the buffer passes the threshold and
  // returns that flush's result; otherwise Ok.
  Status Append(std::string_view lines);
  Status Flush();
  Status Sync();  // Flush, then fsync

 private:
  AppendFile(int fd, std::string path, uint64_t written);
  void Close();

  int fd_ = -1;
  std::string path_;
  std::string buffer_;
  uint64_t written_ = 0;
  size_t flush_threshold_ = kDefaultFlushThreshold;
};

}  // namespace airdrop
