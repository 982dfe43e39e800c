// Small string helpers (the configuration code, flags and reports use them):
// ASCII case folding, trimming, splitting, joining, quoting, and the shortest
// text that reads back to the same number. Not a general string library:
// ASCII only, no locale.
//
// Pure functions; thread-safe.
#pragma once

#include <charconv>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace airdrop::strings {

bool IsSpace(char c);
char ToLowerAscii(char c);
std::string ToLower(std::string_view s);
bool EqualsIgnoreCase(std::string_view a, std::string_view b);

// `s` without leading and trailing whitespace.
std::string_view Trim(std::string_view s);
// The parts between separators; "" gives one empty part, "a," gives {"a", ""}.
std::vector<std::string_view> Split(std::string_view s, char separator);
std::string Join(const std::vector<std::string>& parts, std::string_view separator);
// `s` in double quotes, as is (no escaping).
std::string Quote(std::string_view s);

// Shortest text that reads back to the same value ("-1", "0.0001", "nan").
template <typename T>
std::string Format(T value) {
  if constexpr (std::is_floating_point_v<T>) {
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    return std::string(buffer, result.ptr);
  } else {
    return std::to_string(value);
  }
}

}  // namespace airdrop::strings
