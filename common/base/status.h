// Errors as values: a Status is ok or carries a code saying what kind of
// failure it is and a message naming what is wrong. StatusOr<T> holds either
// a T or a non-ok Status. AIRDROP_RETURN_IF_ERROR and AIRDROP_ASSIGN_OR_RETURN
// pass an error up; AIRDROP_CHECK aborts on a broken invariant (a bug, not bad
// input). Value types, not thread-safe to mutate concurrently (like any
// value).
//
// The codes are the few of absl's (and Reverb's) canonical codes that the
// project tells apart; a caller branches on code(), a person reads message().
#pragma once

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace airdrop {

enum class StatusCode {
  kOk = 0,
  // The caller's input is wrong whatever the state of the system: a
  // configuration value, a flag, an argument, a batch or snapshot that fails
  // validation. Status::Error's code.
  kInvalidArgument,
  // A named thing does not exist: a file (ENOENT), or the folder of one.
  kNotFound,
  // The input is valid but lies past what the system holds now, and may fit
  // later: sampling more items than a table holds.
  kOutOfRange,
  // The input is intact but the system is not in the state the operation
  // needs, and retrying will not help until someone changes that: restoring
  // into a table that is not fresh, a checkpoint of another kind or of a
  // newer format, a file that is not a checkpoint at all, a folder where a
  // file should be (EISDIR, ENOTDIR).
  kFailedPrecondition,
  // The operating system refused access (EACCES, EPERM, EROFS).
  kPermissionDenied,
  // Out of space, quota, memory or file descriptors (ENOSPC, EDQUOT, ...).
  kResourceExhausted,
  // Stored data is lost or damaged: a file that is empty, truncated, fails
  // its checksum or does not parse, or shorter than expected; a read or write
  // the device could not complete (EIO).
  kDataLoss,
  // The operation failed for a reason that is neither the caller's input nor
  // a state they can fix: an OS error not named above, a serialiser that
  // refused.
  kInternal,
};

// "ok", "invalid argument", "not found", ...
const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  // The generic error, with code kInvalidArgument: most errors in the tree
  // report bad input. Where the kind matters to a caller, use the typed
  // constructors below.
  static Status Error(std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message));
  }
  static Status InvalidArgument(std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message));
  }
  static Status NotFound(std::string message) {
    return Status(StatusCode::kNotFound, std::move(message));
  }
  static Status OutOfRange(std::string message) {
    return Status(StatusCode::kOutOfRange, std::move(message));
  }
  static Status FailedPrecondition(std::string message) {
    return Status(StatusCode::kFailedPrecondition, std::move(message));
  }
  static Status PermissionDenied(std::string message) {
    return Status(StatusCode::kPermissionDenied, std::move(message));
  }
  static Status ResourceExhausted(std::string message) {
    return Status(StatusCode::kResourceExhausted, std::move(message));
  }
  static Status DataLoss(std::string message) {
    return Status(StatusCode::kDataLoss, std::move(message));
  }
  static Status Internal(std::string message) {
    return Status(StatusCode::kInternal, std::move(message));
  }
  // An error of `code`, which must not be kOk (AIRDROP_CHECK-like abort):
  // for code that maps a failure to a code first (an errno, a callee's).
  static Status FromCode(StatusCode code, std::string message) {
    if (code == StatusCode::kOk) {
      std::fprintf(stderr, "airdrop: Status::FromCode(kOk, \"%s\")\n", message.c_str());
      std::abort();
    }
    return Status(code, std::move(message));
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  // The message; "ok" for an ok Status.
  const std::string& message() const {
    static const std::string kOk = "ok";
    return ok() ? kOk : message_;
  }
  bool IsNotFound() const { return code_ == StatusCode::kNotFound; }
  bool IsDataLoss() const { return code_ == StatusCode::kDataLoss; }

  // The same error with `context` put before its message (the code is
  // kept): for a caller that says where the error arose. Ok stays ok.
  Status WithPrefix(std::string_view context) const {
    if (ok()) return *this;
    return Status(code_, std::string(context) + message_);
  }

 private:
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kNotFound:
      return "not found";
    case StatusCode::kOutOfRange:
      return "out of range";
    case StatusCode::kFailedPrecondition:
      return "failed precondition";
    case StatusCode::kPermissionDenied:
      return "permission denied";
    case StatusCode::kResourceExhausted:
      return "resource exhausted";
    case StatusCode::kDataLoss:
      return "data loss";
    case StatusCode::kInternal:
      return "internal";
  }
  return "unknown";
}

template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}         // NOLINT: implicit by design
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT
    // A bug, in every build (not only with assertions on): an ok status
    // would make a StatusOr that is neither a value nor an error.
    if (status_.ok()) Die("StatusOr constructed from an ok Status");
  }

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  // The value; aborts, naming the error, when there is none (checked in
  // release builds too: reading an empty optional is undefined behaviour).
  T& value() & { return Checked(); }
  const T& value() const& { return Checked(); }
  T&& value() && { return std::move(Checked()); }
  T* operator->() { return &Checked(); }
  const T* operator->() const { return &Checked(); }
  T& operator*() { return Checked(); }
  const T& operator*() const { return Checked(); }

 private:
  [[noreturn]] static void Die(const std::string& why) {
    std::fprintf(stderr, "airdrop: %s\n", why.c_str());
    std::abort();
  }
  T& Checked() {
    if (!value_) Die("StatusOr has no value: " + status_.message());
    return *value_;
  }
  const T& Checked() const {
    if (!value_) Die("StatusOr has no value: " + status_.message());
    return *value_;
  }

  Status status_;
  std::optional<T> value_;
};

// Aborts with a message when an invariant is broken (a bug, not bad input).
#define AIRDROP_CHECK(cond)                                                         \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                 \
    }                                                                               \
  } while (0)

// Evaluates `expr`, a Status, and returns it from the enclosing function
// (which returns Status or a StatusOr) if it is an error.
#define AIRDROP_RETURN_IF_ERROR(expr)                                        \
  do {                                                                       \
    if (::airdrop::Status airdrop_status_ = (expr); !airdrop_status_.ok()) { \
      return airdrop_status_;                                                \
    }                                                                        \
  } while (0)

// Evaluates `rexpr`, a StatusOr<T>: returns its error from the enclosing
// function, or moves its value into `lhs` (a declaration such as `auto x` or
// an existing variable; a type with a comma needs an alias). One statement,
// not an expression; the StatusOr lives in a variable named after the line.
#define AIRDROP_ASSIGN_OR_RETURN(lhs, rexpr) \
  AIRDROP_ASSIGN_OR_RETURN_IMPL_(AIRDROP_STATUS_CONCAT_(airdrop_statusor_, __LINE__), lhs, rexpr)

#define AIRDROP_STATUS_CONCAT_INNER_(a, b) a##b
#define AIRDROP_STATUS_CONCAT_(a, b) AIRDROP_STATUS_CONCAT_INNER_(a, b)
// `statusor` is a name and `lhs` a declaration: neither can be parenthesised.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define AIRDROP_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, rexpr) \
  auto statusor = (rexpr);                                   \
  if (!statusor.ok()) {                                      \
    return statusor.status();                                \
  }                                                          \
  lhs = std::move(statusor).value()
// NOLINTEND(bugprone-macro-parentheses)

}  // namespace airdrop
