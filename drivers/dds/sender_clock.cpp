#include "drivers/dds/sender_clock.hpp"

#include <algorithm>

namespace omav::dds {

namespace {

// |a − b| ≤ limit without overflow.
bool near(std::int64_t a, std::int64_t b, std::int64_t limit) noexcept {
  std::int64_t d = 0;
  if (__builtin_sub_overflow(a, b, &d)) return false;
  return d <= limit && d >= -limit;
}

}  // namespace

void SenderClockMap::seat(std::int64_t candidate) noexcept {
  window_[0] = candidate;
  n_ = 1;
  next_ = 1;
  offset_ = candidate;
  suspects_ = 0;
}

bool SenderClockMap::observe(std::int64_t sender_ns, std::int64_t receive_ns) noexcept {
  if (!p_.estimate) return false;
  std::int64_t candidate = 0;
  if (__builtin_sub_overflow(receive_ns, sender_ns, &candidate)) return false;
  if (n_ == 0) {
    seat(candidate);
    return true;
  }
  if (near(candidate, offset_, p_.max_step_ns)) {
    window_[next_] = candidate;
    next_ = (next_ + 1) % kWindow;
    n_ = std::min(n_ + 1, kWindow);
    offset_ = *std::min_element(window_.begin(), window_.begin() + static_cast<std::ptrdiff_t>(n_));
    suspects_ = 0;
    return true;
  }
  if (suspects_ > 0 && near(candidate, suspect_, p_.max_step_ns)) {
    ++suspects_;
  } else {
    suspect_ = candidate;
    suspects_ = 1;
  }
  if (suspects_ >= p_.confirm) {
    seat(candidate);
    ++resyncs_;
    return true;
  }
  return false;
}

std::int64_t SenderClockMap::to_local(std::int64_t sender_ns) const noexcept {
  std::int64_t t = 0;
  if (__builtin_add_overflow(sender_ns, offset_ns(), &t)) return sender_ns > 0 ? INT64_MAX : INT64_MIN;
  return t;
}

}  // namespace omav::dds
