#pragma once
// Lock-free single-writer / single-reader exchange of a value (a triple buffer).
// Used for state estimate → NMPC and wrench trajectory → allocation. The writer never waits
// for the reader and the reader always gets the newest complete value; no torn reads.
// Three slots: the writer owns one ("back"), the reader owns one ("front"), the third is
// the "middle" slot exchanged atomically together with a fresh flag. All members are
// noexcept, never block, never allocate.
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace omav::hal {

template <typename T>
class TripleBuffer {
  // T's copy must neither throw nor allocate (fixed-size data; Eigen's fixed-size types
  // qualify although their assignment is not declared noexcept).
  static_assert(std::is_copy_assignable_v<T> && std::is_destructible_v<T>, "T must be copyable");

 public:
  TripleBuffer() noexcept = default;
  explicit TripleBuffer(const T& init) noexcept {
    for (auto& s : slots_) s = init;
  }

  /// Writer side (one thread only): publish a copy of v. Real-time safe: noexcept, wait-free.
  void write(const T& v) noexcept {
    slots_[back_] = v;
    publish();
  }

  /// Writer side: fill the back slot in place, then publish(). Real-time safe.
  T& back() noexcept { return slots_[back_]; }
  void publish() noexcept {
    const std::uint8_t prev =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = prev & kIndexMask;
    writes_.fetch_add(1, std::memory_order_relaxed);
  }

  /// Reader side (one thread only): take the newest value if one arrived since the last
  /// read. Returns true if `out` was updated with a new value. Real-time safe: wait-free.
  bool read(T& out) noexcept {
    if (!update()) return false;
    out = slots_[front_];
    return true;
  }

  /// Reader side: swap in the newest value if any (true if new) and expose it in place.
  bool update() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = prev & kIndexMask;
    return true;
  }
  const T& front() const noexcept { return slots_[front_]; }

  /// Number of publish() calls (any thread may read it).
  std::uint64_t writes() const noexcept { return writes_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free, "the exchange must not lock");
  T slots_[3]{};
  std::uint8_t back_{0};                // writer's slot
  std::uint8_t front_{1};               // reader's slot
  std::atomic<std::uint8_t> middle_{2};  // exchanged slot | fresh flag
  std::atomic<std::uint64_t> writes_{0};
};

}  // namespace omav::hal
