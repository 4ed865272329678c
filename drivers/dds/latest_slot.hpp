#pragma once
// The newest value from one producer thread to one consumer thread: a triple buffer.
// publish() and read() are wait-free, noexcept, allocation-free and lock-free (one atomic
// exchange each); no value is ever read while it is written (no data race, unlike a seqlock on
// non-atomic data). Overflow policy: a value the consumer has not read is replaced by a newer
// one (latest wins).
#include <array>
#include <atomic>
#include <cstdint>

namespace omav::dds {

template <class T>
class LatestSlot {
 public:
  /// Producer: makes v the newest value.
  void publish(const T& v) noexcept {
    buf_[back_] = v;
    const std::uint8_t prev = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh),
                                               std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(prev & kIndex);
  }
  /// Consumer: the newest value published so far (false if none ever was).
  bool read(T& out) noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) != 0) {
      const std::uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = static_cast<std::uint8_t>(prev & kIndex);
      has_ = true;
    }
    if (!has_) return false;
    out = buf_[front_];
    return true;
  }

 private:
  static constexpr std::uint8_t kIndex = 3, kFresh = 4;
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free, "the exchange must not lock");
  std::array<T, 3> buf_{};
  std::atomic<std::uint8_t> middle_{1};
  std::uint8_t back_{0};   // producer's
  std::uint8_t front_{2};  // consumer's
  bool has_{false};        // consumer's
};

}  // namespace omav::dds
