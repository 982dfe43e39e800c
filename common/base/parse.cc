#include "common/base/parse.h"

#include <charconv>
#include <string>
#include <system_error>
#include <type_traits>

#include "common/base/strings.h"

namespace airdrop {

template <typename T>
std::optional<T> ParseNumber(std::string_view text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (text.empty() || result.ec != std::errc() || result.ptr != end) {
    return std::nullopt;
  }
  return value;
}

template <typename T>
StatusOr<T> ParseNumberIn(std::string_view text, T min, T max) {
  constexpr bool kInteger = std::is_integral_v<T>;
  if (text.empty()) {
    return Status::Error(kInteger ? "empty value, expected an integer"
                                  : "empty value, expected a number");
  }
  const std::optional<T> value = ParseNumber<T>(text);
  if (!value) {
    return Status::Error(kInteger ? "not an integer" : "not a number");
  }
  // Written so that NaN fails too.
  if (!(*value >= min && *value <= max)) {
    return Status::Error("must be in [" + strings::Format(min) + ", " + strings::Format(max) + "]");
  }
  return *value;
}

#define AIRDROP_PARSE_NUMBER(T)                               \
  template std::optional<T> ParseNumber<T>(std::string_view); \
  template StatusOr<T> ParseNumberIn<T>(std::string_view, T, T);
AIRDROP_PARSE_NUMBER(int)
AIRDROP_PARSE_NUMBER(long)
AIRDROP_PARSE_NUMBER(long long)
AIRDROP_PARSE_NUMBER(unsigned)
AIRDROP_PARSE_NUMBER(unsigned long)
AIRDROP_PARSE_NUMBER(unsigned long long)
AIRDROP_PARSE_NUMBER(float)
AIRDROP_PARSE_NUMBER(double)
#undef AIRDROP_PARSE_NUMBER

}  // namespace airdrop
