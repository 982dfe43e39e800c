#include "replay/selectors/prioritized.h"

#include <algorithm>
#include <array>

#include "common/base/status.h"

namespace airdrop::replay {
namespace {
// Prefixes are generated and descended in groups of this many (stack scratch,
// so sampling never allocates).
constexpr std::size_t kPrefixGroup = 64;
}  // namespace

PrioritizedSelector::PrioritizedSelector(std::size_t capacity) : tree_(capacity) {}

void PrioritizedSelector::Insert(std::size_t slot, double priority) {
  AIRDROP_CHECK(!tree_.InUse(slot));
  tree_.Set(slot, priority);
  ++size_;
}

void PrioritizedSelector::Update(std::size_t slot, double priority) {
  AIRDROP_CHECK(tree_.InUse(slot));
  tree_.Set(slot, priority);
}

void PrioritizedSelector::UpdateMany(std::span<const std::size_t> slots,
                                     std::span<const double> priorities) {
  for (std::size_t slot : slots) {
    AIRDROP_CHECK(tree_.InUse(slot));
  }
  tree_.SetMany(slots, priorities);
}

void PrioritizedSelector::Delete(std::size_t slot) {
  AIRDROP_CHECK(tree_.InUse(slot));
  tree_.Clear(slot);
  --size_;
}

void PrioritizedSelector::Sample(Rng& rng, std::span<std::size_t> slots,
                                 std::span<double> probabilities) {
  AIRDROP_CHECK(slots.size() == probabilities.size());
  AIRDROP_CHECK(size_ > 0);
  const double total = tree_.Total();
  AIRDROP_CHECK(total > 0.0);
  const std::size_t n = slots.size();
  const double segment = total / static_cast<double>(n);
  std::array<double, kPrefixGroup> prefixes{};
  for (std::size_t begin = 0; begin < n; begin += kPrefixGroup) {
    const std::size_t count = std::min(kPrefixGroup, n - begin);
    for (std::size_t i = 0; i < count; ++i) {
      prefixes[i] = (static_cast<double>(begin + i) + rng.Uniform()) * segment;
    }
    tree_.FindMany(std::span<const double>(prefixes.data(), count), slots.subspan(begin, count));
  }
  for (std::size_t i = 0; i < n; ++i) {
    probabilities[i] = tree_.Get(slots[i]) / total;
  }
}

double PrioritizedSelector::MinProbability() const {
  const double total = tree_.Total();
  if (size_ == 0 || total <= 0.0) {
    return 0.0;
  }
  return tree_.Min() / total;
}

}  // namespace airdrop::replay
