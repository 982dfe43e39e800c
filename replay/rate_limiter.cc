#include "replay/rate_limiter.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace airdrop::replay {

StatusOr<RateLimiter> RateLimiter::Create(double samples_per_insert,
                                          std::uint64_t min_size_to_sample, double error_buffer) {
  if (!(std::isfinite(samples_per_insert) && samples_per_insert > 0.0)) {
    return Status::Error("rate_limiter.samples_per_insert must be finite and > 0, got " +
                         std::to_string(samples_per_insert));
  }
  if (min_size_to_sample < 1) {
    return Status::Error("rate_limiter.min_size_to_sample must be >= 1, got " +
                         std::to_string(min_size_to_sample));
  }
  const double min_error_buffer = std::max(1.0, samples_per_insert);
  if (!(std::isfinite(error_buffer) && error_buffer >= min_error_buffer)) {
    return Status::Error(
        "rate_limiter.error_buffer must be finite and >= max(1, "
        "samples_per_insert) = " +
        std::to_string(min_error_buffer) + ", got " + std::to_string(error_buffer));
  }
  return RateLimiter(samples_per_insert, min_size_to_sample, error_buffer);
}

RateLimiter::RateLimiter(double samples_per_insert, std::uint64_t min_size_to_sample,
                         double error_buffer)
    : samples_per_insert_(samples_per_insert),
      min_size_to_sample_(min_size_to_sample),
      error_buffer_(error_buffer),
      min_diff_(samples_per_insert * static_cast<double>(min_size_to_sample) - error_buffer),
      max_diff_(samples_per_insert * static_cast<double>(min_size_to_sample) + error_buffer) {}

double RateLimiter::diff() const {
  return static_cast<double>(inserts_) * samples_per_insert_ - static_cast<double>(samples_);
}

bool RateLimiter::CanSample(std::size_t n) const {
  if (size() < min_size_to_sample_) {
    return false;
  }
  return diff() - static_cast<double>(n) >= min_diff_;
}

bool RateLimiter::CanInsert(std::size_t n) const {
  if (size() < min_size_to_sample_) {
    return true;
  }
  return diff() + static_cast<double>(n) * samples_per_insert_ <= max_diff_;
}

void RateLimiter::Insert(std::size_t n) { inserts_ += n; }

void RateLimiter::Sample(std::size_t n) { samples_ += n; }

void RateLimiter::Delete(std::size_t n) {
  AIRDROP_CHECK(n <= size());
  deletes_ += n;
}

Status RateLimiter::RestoreCounts(std::uint64_t inserts, std::uint64_t samples,
                                  std::uint64_t deletes) {
  if (deletes > inserts) {
    return Status::Error("rate_limiter: deletes (" + std::to_string(deletes) +
                         ") must be <= inserts (" + std::to_string(inserts) + ")");
  }
  inserts_ = inserts;
  samples_ = samples;
  deletes_ = deletes;
  return Status::Ok();
}

bool RateLimiter::IsDeadlockFree(std::size_t insert_batch, std::size_t sample_batch) const {
  return max_diff_ - min_diff_ >= static_cast<double>(insert_batch) * samples_per_insert_ +
                                      static_cast<double>(sample_batch);
}

}  // namespace airdrop::replay
