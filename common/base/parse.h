// Strict number parsing, the one used for flags, --set overrides and the
// CSV logs read back on resume: the whole text must be the number (no
// leading or trailing space, no '+', decimal digits; for floating point also
// an exponent, "inf" and "nan", as std::from_chars reads them, in every
// locale), and the value must fit the type.
//
// Pure functions; thread-safe.
#pragma once

#include <optional>
#include <string_view>

#include "common/base/status.h"

namespace airdrop {

// T is one of int, long, long long, their unsigned types, float or double.
// nullopt if `text` is empty, holds anything besides the number, or the
// value does not fit T.
template <typename T>
std::optional<T> ParseNumber(std::string_view text);

// ParseNumber, then min <= value <= max. The error says what is wrong:
// "empty value, expected an integer" (or "a number"), "not an integer" (or
// "not a number"), "must be in [min, max]".
template <typename T>
StatusOr<T> ParseNumberIn(std::string_view text, T min, T max);

}  // namespace airdrop
