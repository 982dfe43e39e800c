#include "replay/selectors/uniform.h"

#include <cmath>

#include "common/base/status.h"

namespace airdrop::replay {
namespace {
void CheckPriority(double priority) { AIRDROP_CHECK(priority >= 0.0 && std::isfinite(priority)); }
}  // namespace

UniformSelector::UniformSelector(std::size_t capacity) : position_(capacity, kFree) {
  AIRDROP_CHECK(capacity >= 1);
  occupied_.reserve(capacity);
}

void UniformSelector::Insert(std::size_t slot, double priority) {
  AIRDROP_CHECK(slot < position_.size() && position_[slot] == kFree);
  CheckPriority(priority);
  position_[slot] = occupied_.size();
  occupied_.push_back(slot);
}

void UniformSelector::Update(std::size_t slot, double priority) {
  AIRDROP_CHECK(slot < position_.size() && position_[slot] != kFree);
  CheckPriority(priority);
}

void UniformSelector::Delete(std::size_t slot) {
  AIRDROP_CHECK(slot < position_.size() && position_[slot] != kFree);
  const std::size_t index = position_[slot];
  const std::size_t last = occupied_.back();
  occupied_[index] = last;
  position_[last] = index;
  occupied_.pop_back();
  position_[slot] = kFree;
}

void UniformSelector::Sample(Rng& rng, std::span<std::size_t> slots,
                             std::span<double> probabilities) {
  AIRDROP_CHECK(slots.size() == probabilities.size());
  AIRDROP_CHECK(!occupied_.empty());
  const double probability = 1.0 / static_cast<double>(occupied_.size());
  for (std::size_t i = 0; i < slots.size(); ++i) {
    slots[i] = occupied_[rng.UniformInt(occupied_.size())];
    probabilities[i] = probability;
  }
}

double UniformSelector::MinProbability() const {
  return occupied_.empty() ? 0.0 : 1.0 / static_cast<double>(occupied_.size());
}

}  // namespace airdrop::replay
