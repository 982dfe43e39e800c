// Small, fast, reproducible random numbers. Rng is a value type (copying it
// copies the stream); not thread-safe: give each thread its own. state() /
// set_state() save and restore a stream exactly (for checkpoints).
//
// Streams are derived from (seed, stream id) with SplitMix64, so episode i of
// an evaluation can be regenerated from (eval seed, i) alone, whatever the
// vector width or process that runs it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace airdrop {

// SplitMix64 finaliser: a good 64-bit mixing function.
inline uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

inline uint64_t DeriveSeed(uint64_t seed, uint64_t stream) {
  return Mix64(Mix64(seed) ^ Mix64(stream + 0x632BE59BD9B4E019ULL));
}

// Everything an Rng's future output depends on.
struct RngState {
  std::array<uint64_t, 4> words{};
  double spare_normal = 0.0;
  bool has_spare_normal = false;
};

// xoshiro256** (Blackman & Vigna), seeded through SplitMix64.
class Rng {
 public:
  using result_type = uint64_t;
  explicit Rng(uint64_t seed = 1) { Seed(seed); }
  Rng(uint64_t seed, uint64_t stream) { Seed(DeriveSeed(seed, stream)); }

  void Seed(uint64_t seed) {
    uint64_t x = seed;
    for (auto& word : s_) {
      x += 0x9E3779B97F4A7C15ULL;
      uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      word = z ^ (z >> 31);
    }
    has_spare_normal_ = false;
  }

  RngState state() const {
    return {{s_[0], s_[1], s_[2], s_[3]}, spare_normal_, has_spare_normal_};
  }
  // Continues exactly where the Rng that gave `state` was. An all-zero
  // state is xoshiro's one fixed point; set_state returns false and leaves
  // the Rng unchanged for it.
  bool set_state(const RngState& state) {
    if (state.words[0] == 0 && state.words[1] == 0 && state.words[2] == 0 && state.words[3] == 0) {
      return false;
    }
    for (int i = 0; i < 4; ++i) {
      s_[i] = state.words[static_cast<size_t>(i)];
    }
    spare_normal_ = state.spare_normal;
    has_spare_normal_ = state.has_spare_normal;
    return true;
  }

  static constexpr uint64_t min() { return 0; }
  static constexpr uint64_t max() { return std::numeric_limits<uint64_t>::max(); }

  uint64_t operator()() { return Next(); }

  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift, negligible bias).
  uint64_t UniformInt(uint64_t n) {
    __extension__ using Wide = unsigned __int128;
    return static_cast<uint64_t>((static_cast<Wide>(Next()) * n) >> 64);
  }
  // Standard normal (Marsaglia polar method).
  double Normal() {
    if (has_spare_normal_) {
      has_spare_normal_ = false;
      return spare_normal_;
    }
    double u, v, s;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_normal_ = v * f;
    has_spare_normal_ = true;
    return u * f;
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4]{};
  double spare_normal_ = 0.0;
  bool has_spare_normal_ = false;
};

}  // namespace airdrop
