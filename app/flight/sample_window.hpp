#pragma once
// The state stream over a sliding window of allocation ticks: new samples and samples withheld
// from the controllers (invalid, stale, future, gated), for the pre-arm check and the
// degraded-state rule (app/flight/mode_machine.hpp). Fixed memory (kMaxTicks), noexcept.
#include <array>
#include <cstdint>

namespace omav::flight {

class SampleWindow {
 public:
  static constexpr int kMaxTicks = 400;  // 2 s at 200 Hz

  void set_length(int ticks) noexcept { n_ = ticks < 1 ? 1 : (ticks > kMaxTicks ? kMaxTicks : ticks); }
  /// One allocation tick's counts.
  void push(std::uint32_t fresh, std::uint32_t withheld) noexcept {
    const auto i = static_cast<std::size_t>(head_);
    new_sum_ += fresh - new_[i];
    withheld_sum_ += withheld - withheld_[i];
    new_[i] = fresh;
    withheld_[i] = withheld;
    head_ = (head_ + 1) % n_;
    if (filled_ < n_) ++filled_;
  }
  void clear() noexcept {
    new_.fill(0);
    withheld_.fill(0);
    new_sum_ = withheld_sum_ = 0;
    head_ = filled_ = 0;
  }
  bool full() const noexcept { return filled_ >= n_; }
  std::uint32_t new_samples() const noexcept { return new_sum_; }
  std::uint32_t withheld() const noexcept { return withheld_sum_; }
  int length() const noexcept { return n_; }

 private:
  std::array<std::uint32_t, kMaxTicks> new_{}, withheld_{};
  std::uint32_t new_sum_{0}, withheld_sum_{0};
  int n_{200};
  int head_{0};
  int filled_{0};
};

}  // namespace omav::flight
