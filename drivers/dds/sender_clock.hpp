#pragma once
// Maps a publisher's header.stamp (its own clock: ROS time, usually the wall clock of another
// machine) onto omav's monotonic time base (hal::Clock), with an estimate of the offset
// local − sender from the samples themselves:
//   candidate_k = receive_ns_k − sender_ns_k = offset + delay_k   (delay_k ≥ 0)
//   offset ≈ min over the last kWindow consistent candidates       (the least-delayed sample)
// A candidate more than max_step_ns from the estimate is not used: it is a bogus stamp (stale,
// or from the future) unless `confirm` consecutive ones agree with each other, which is a
// sender clock that jumped (a restart, a wall-clock step): the estimate is then re-seated on
// them (counted in resyncs()). So one bad stamp never moves the mapping, and a genuine jump
// costs confirm − 1 samples. With estimate = false the offset is fixed at fixed_offset_ns
// (a sender on this host's CLOCK_MONOTONIC, e.g. the plant bridge: 0).
// observe() and to_local() are noexcept, allocation-free, O(kWindow).
#include <array>
#include <cstddef>
#include <cstdint>

namespace omav::dds {

struct SenderClockParams {
  bool estimate{true};
  std::int64_t fixed_offset_ns{0};       // used when estimate is false
  std::int64_t max_step_ns{20'000'000};  // a candidate this far from the estimate is suspect
  int confirm{3};                        // consecutive agreeing suspects re-seat the estimate
};

class SenderClockMap {
 public:
  static constexpr std::size_t kWindow = 32;
  explicit SenderClockMap(const SenderClockParams& p = {}) noexcept : p_(p) {}

  /// One sample's stamps; returns whether its candidate offset was used.
  bool observe(std::int64_t sender_ns, std::int64_t receive_ns) noexcept;
  /// True once an offset is known (always with estimate = false).
  bool ready() const noexcept { return !p_.estimate || n_ > 0; }
  /// sender_ns on omav's time base (only meaningful when ready()).
  std::int64_t to_local(std::int64_t sender_ns) const noexcept;
  std::int64_t offset_ns() const noexcept { return p_.estimate ? offset_ : p_.fixed_offset_ns; }
  std::uint64_t resyncs() const noexcept { return resyncs_; }

 private:
  void seat(std::int64_t candidate) noexcept;
  SenderClockParams p_;
  std::array<std::int64_t, kWindow> window_{};
  std::size_t n_{0}, next_{0};
  std::int64_t offset_{0};
  std::int64_t suspect_{0};
  int suspects_{0};
  std::uint64_t resyncs_{0};
};

}  // namespace omav::dds
