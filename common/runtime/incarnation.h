// A process incarnation: a random 64-bit id drawn once per process start, so
// peers tell a restarted process (same name, new id) from the one before,
// and data from an earlier life of a process is kept apart from the new one.
// Thread-safety: NewIncarnation() may be called from any thread.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

#include "common/base/random.h"

namespace airdrop {

// Never 0 (0 means "none" on the wire).
inline uint64_t NewIncarnation() {
  std::random_device device;
  const uint64_t entropy = (static_cast<uint64_t>(device()) << 32) ^ device();
  const uint64_t clock =
      static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  const uint64_t id = Mix64(entropy ^ Mix64(clock ^ (static_cast<uint64_t>(getpid()) << 40)));
  return id == 0 ? 1 : id;
}

// 16 hex digits, as in file names and logs.
inline std::string IncarnationHex(uint64_t incarnation) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016" PRIx64, incarnation);
  return buf;
}

}  // namespace airdrop
