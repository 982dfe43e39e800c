// Helpers shared by the airdrop_dds sources; not part of the library's API.
#pragma once

#include <fastdds/rtps/common/Time_t.h>

#include <chrono>
#include <cstdint>

namespace airdrop::dds::internal {

// A std::chrono timeout as a Fast DDS duration (negative counts as zero,
// beyond ~68 years saturates).
inline eprosima::fastrtps::Duration_t ToDuration(std::chrono::nanoseconds timeout) {
  constexpr std::int64_t kMaxSeconds = 0x7ffffffe;  // below Time_t::INFINITE_SECONDS
  const std::int64_t ns = timeout.count() > 0 ? timeout.count() : 0;
  const std::int64_t seconds = ns / 1'000'000'000;
  if (seconds > kMaxSeconds) {
    return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(kMaxSeconds), 0);
  }
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(seconds),
                                        static_cast<std::uint32_t>(ns % 1'000'000'000));
}

}  // namespace airdrop::dds::internal
