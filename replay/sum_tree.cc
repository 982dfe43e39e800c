#include "replay/sum_tree.h"

#include <algorithm>
#include <limits>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "common/base/status.h"

namespace airdrop::replay {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr std::size_t kFanout = SumTree::kFanout;
// Prefixes are descended in groups of this many by FindMany (stack scratch).
constexpr std::size_t kFindGroup = 64;
// SetMany prefetches this many of the lowest levels; above them a tree of
// 10^6 leaves holds under 16 kB per level, which stays cached.
constexpr std::size_t kPrefetchLevels = 3;

std::size_t RoundUpToFanout(std::size_t n) { return (n + kFanout - 1) / kFanout * kFanout; }

// Pairwise order: short dependency chains, and it vectorises.
inline double SumOfBlock(const double* block) {
  return ((block[0] + block[1]) + (block[2] + block[3])) +
         ((block[4] + block[5]) + (block[6] + block[7]));
}

inline double Smaller(double a, double b) { return b < a ? b : a; }

inline double MinOfBlock(const double* block) {
  return Smaller(Smaller(Smaller(block[0], block[1]), Smaller(block[2], block[3])),
                 Smaller(Smaller(block[4], block[5]), Smaller(block[6], block[7])));
}

// Chooses the child of a node (its eight children in `block`) whose
// cumulative range contains `*prefix`, and makes `*prefix` relative to that
// child. Requires the block to hold at least one child > 0 and *prefix >= 0.
//
// The child returned is the first i with *prefix < cumulative[i]. Since the
// sequential cumulative sums are non-decreasing and cumulative[i] >
// cumulative[i-1] implies block[i] > 0, that child always has a priority > 0.
// If rounding leaves *prefix at or beyond the last cumulative sum, the last
// child > 0 is taken.
inline std::size_t ChooseChildScalar(const double* block, double* prefix) {
  const double target = *prefix;
  double running = 0.0;
  double before = 0.0;    // the largest cumulative sum <= target
  std::size_t below = 0;  // children whose whole range lies below target
  for (std::size_t i = 0; i < kFanout; ++i) {
    running += block[i];
    const bool is_below = running <= target;
    before = is_below ? running : before;
    below += static_cast<std::size_t>(is_below);
  }
  if (below == kFanout) [[unlikely]] {
    below = kFanout - 1;
    while (block[below] == 0.0) {
      --below;
    }
    before = 0.0;
    for (std::size_t i = 0; i < below; ++i) {
      before += block[i];
    }
  }
  *prefix = target - before;
  return below;
}

#if defined(__AVX512F__)
// The same choice with the eight cumulative sums computed in one register
// (a Hillis-Steele scan). Its sums are rounded in a different order, so the
// few cases the scalar argument does not cover (no sum above the prefix, or
// a chosen child of priority 0) are handed to ChooseChildScalar.
inline std::size_t ChooseChild(const double* block, double* prefix) {
  const __m512i children = _mm512_castpd_si512(_mm512_load_pd(block));
  const __m512i zero = _mm512_setzero_si512();
  __m512d cumulative = _mm512_castsi512_pd(children);
  cumulative = _mm512_add_pd(cumulative, _mm512_castsi512_pd(_mm512_alignr_epi64(
                                             _mm512_castpd_si512(cumulative), zero, 7)));
  cumulative = _mm512_add_pd(cumulative, _mm512_castsi512_pd(_mm512_alignr_epi64(
                                             _mm512_castpd_si512(cumulative), zero, 6)));
  cumulative = _mm512_add_pd(cumulative, _mm512_castsi512_pd(_mm512_alignr_epi64(
                                             _mm512_castpd_si512(cumulative), zero, 4)));
  const __mmask8 above = _mm512_cmp_pd_mask(cumulative, _mm512_set1_pd(*prefix), _CMP_GT_OQ);
  const unsigned chosen = static_cast<unsigned>(__builtin_ctz(above | 0x100u));
  if (chosen == kFanout || block[chosen] == 0.0) [[unlikely]] {
    return ChooseChildScalar(block, prefix);
  }
  // before[i] = cumulative[i - 1], before[0] = 0.
  alignas(64) double before[kFanout];
  _mm512_store_pd(
      before, _mm512_castsi512_pd(_mm512_alignr_epi64(_mm512_castpd_si512(cumulative), zero, 7)));
  *prefix -= before[chosen];
  return chosen;
}
#else
inline std::size_t ChooseChild(const double* block, double* prefix) {
  return ChooseChildScalar(block, prefix);
}
#endif

inline double ClampPrefix(double prefix) { return prefix > 0.0 ? prefix : 0.0; }  // NaN -> 0

}  // namespace

SumTree::SumTree(std::size_t capacity) : capacity_(capacity), min_(kInfinity) {
  AIRDROP_CHECK(capacity >= 1);
  std::size_t nodes = capacity;  // nodes on the current level
  std::size_t offset = 0;
  while (true) {
    AIRDROP_CHECK(num_levels_ < kMaxLevels);
    level_offset_[num_levels_++] = offset;
    offset += RoundUpToFanout(nodes);
    if (nodes <= kFanout) {
      break;  // this level is a single block: the top
    }
    nodes = (nodes + kFanout - 1) / kFanout;
  }
  sums_.assign(offset, 0.0);
  mins_.assign(offset, kInfinity);
}

bool SumTree::InUse(std::size_t index) const {
  AIRDROP_CHECK(index < capacity_);
  return mins_[index] != kInfinity;
}

void SumTree::Set(std::size_t index, double priority) {
  AIRDROP_CHECK(index < capacity_);
  AIRDROP_CHECK(priority >= 0.0 && priority < kInfinity);  // also rejects NaN
  sums_[index] = priority;
  mins_[index] = priority;
  UpdateAncestors(index);
}

void SumTree::SetMany(std::span<const std::size_t> indices, std::span<const double> priorities) {
  AIRDROP_CHECK(indices.size() == priorities.size());
  // The top levels are few nodes and stay cached; the lowest ones miss.
  const std::size_t prefetch_levels = std::min<std::size_t>(num_levels_, kPrefetchLevels);
  for (std::size_t index : indices) {
    AIRDROP_CHECK(index < capacity_);
    std::size_t node = index;
    for (std::size_t level = 0; level < prefetch_levels; ++level) {
      __builtin_prefetch(&sums_[level_offset_[level] + node], /*rw=*/1);
      __builtin_prefetch(&mins_[level_offset_[level] + node], /*rw=*/1);
      node /= kFanout;
    }
  }
  for (std::size_t i = 0; i < indices.size(); ++i) {
    Set(indices[i], priorities[i]);
  }
}

void SumTree::Clear(std::size_t index) {
  AIRDROP_CHECK(index < capacity_);
  sums_[index] = 0.0;
  mins_[index] = kInfinity;
  UpdateAncestors(index);
}

void SumTree::UpdateAncestors(std::size_t index) {
  double* sums = sums_.data();
  double* mins = mins_.data();
  std::size_t node = index;
  for (std::size_t level = 1; level < num_levels_; ++level) {
    const std::size_t parent = node / kFanout;
    const std::size_t children = level_offset_[level - 1] + parent * kFanout;
    const std::size_t at = level_offset_[level] + parent;
    sums[at] = SumOfBlock(sums + children);
    mins[at] = MinOfBlock(mins + children);
    node = parent;
  }
  const std::size_t top = level_offset_[num_levels_ - 1];
  total_ = SumOfBlock(sums + top);
  min_ = MinOfBlock(mins + top);
}

std::size_t SumTree::Find(double prefix) const {
  AIRDROP_CHECK(total_ > 0.0);
  prefix = ClampPrefix(prefix);
  const double* sums = sums_.data();
  std::size_t node = 0;
  for (std::size_t level = num_levels_; level-- > 0;) {
    node = node * kFanout + ChooseChild(sums + level_offset_[level] + node * kFanout, &prefix);
  }
  return node;
}

void SumTree::FindMany(std::span<const double> prefixes, std::span<std::size_t> leaves) const {
  AIRDROP_CHECK(prefixes.size() == leaves.size());
  if (prefixes.empty()) {
    return;
  }
  AIRDROP_CHECK(total_ > 0.0);
  const double* sums = sums_.data();
  std::array<double, kFindGroup> remaining{};
  for (std::size_t begin = 0; begin < prefixes.size(); begin += kFindGroup) {
    const std::size_t count = std::min(kFindGroup, prefixes.size() - begin);
    std::size_t* nodes = leaves.data() + begin;
    for (std::size_t i = 0; i < count; ++i) {
      remaining[i] = ClampPrefix(prefixes[begin + i]);
      nodes[i] = 0;
    }
    // Level by level: the loads of one level are independent across prefixes,
    // so prefetching them all first lets their cache misses overlap.
    for (std::size_t level = num_levels_; level-- > 0;) {
      const double* base = sums + level_offset_[level];
      for (std::size_t i = 0; i < count; ++i) {
        __builtin_prefetch(base + nodes[i] * kFanout);
      }
      for (std::size_t i = 0; i < count; ++i) {
        nodes[i] = nodes[i] * kFanout + ChooseChild(base + nodes[i] * kFanout, &remaining[i]);
      }
    }
  }
}

}  // namespace airdrop::replay
