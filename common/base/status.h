// Errors as values: a Status is ok or carries a message naming what is wrong.
// StatusOr<T> holds either a T or a non-ok Status. Value types, not
// thread-safe to mutate concurrently (like any value).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>

namespace airdrop {

class [[nodiscard]] Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(std::move(message)); }

  bool ok() const { return !message_.has_value(); }
  const std::string& message() const {
    static const std::string kOk = "ok";
    return message_ ? *message_ : kOk;
  }

 private:
  explicit Status(std::string message) : message_(std::move(message)) {}
  std::optional<std::string> message_;
};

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

}  // namespace airdrop
