#pragma once
// Fixed-size lock-free ring, one producer thread and one consumer thread. The storage is
// allocated by the constructor (start-up); push() and pop() are noexcept, wait-free and
// never allocate or lock. A push into a full ring is refused and counted (drop-newest), so
// a stalled consumer can never block the producer.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace omav::telemetry {

template <typename T>
class SpscRing {
 public:
  /// Start-up: room for `capacity` (≥ 1) elements.
  explicit SpscRing(std::size_t capacity) : buf_(capacity) {
    if (capacity == 0) throw std::invalid_argument("SpscRing: capacity must be >= 1");
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  /// Producer thread only. False (counted in dropped()) if the ring is full.
  bool push(const T& v) noexcept {
    const std::uint64_t h = head_.load(std::memory_order_relaxed);
    const std::uint64_t fill = h - tail_.load(std::memory_order_acquire);
    if (fill >= buf_.size()) {
      dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return false;
    }
    buf_[static_cast<std::size_t>(h % buf_.size())] = v;
    head_.store(h + 1, std::memory_order_release);
    if (fill + 1 > high_water_.load(std::memory_order_relaxed))
      high_water_.store(fill + 1, std::memory_order_relaxed);
    return true;
  }
  /// Consumer thread only. False if the ring is empty.
  bool pop(T& out) noexcept {
    const std::uint64_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    out = buf_[static_cast<std::size_t>(t % buf_.size())];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }

  std::size_t capacity() const noexcept { return buf_.size(); }
  /// Elements accepted by push() so far (any thread may read).
  std::uint64_t pushed() const noexcept { return head_.load(std::memory_order_acquire); }
  /// Elements refused because the ring was full.
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  /// The largest fill level a push() has left.
  std::uint64_t high_water() const noexcept { return high_water_.load(std::memory_order_relaxed); }

 private:
  std::vector<T> buf_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // written by the producer
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // written by the consumer
  alignas(64) std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> high_water_{0};
};

}  // namespace omav::telemetry
