#pragma once
// The trajectories `track FILE` can fly (issue 12): a fixed table of pre-allocated
// SampledTrajectory objects (3.5 MB each, allocated at start-up by the composer), filled outside
// the real-time threads (the operator handler of omav_fc, omav_sim's mission loader) and read by
// both halves of the flight step by index. A slot is written only while it is free: the flight
// step publishes which slots it (or the control half, until it has acknowledged the newest
// reference) may still read, AllocationStatus::slots_in_use.
#include <array>
#include <cstdint>

#include "core/reference/sampled_trajectory.hpp"

namespace omav::flight {

struct TrajectorySlots {
  static constexpr int kMaxSlots = 16;
  std::array<const SampledTrajectory*, kMaxSlots> slot{};  // fixed at start-up
  int n{0};
  const SampledTrajectory* get(std::int32_t i) const noexcept {
    return (i >= 0 && i < n && i < kMaxSlots) ? slot[static_cast<std::size_t>(i)] : nullptr;
  }
};

/// One bit per slot.
inline std::uint32_t slot_bit(std::int32_t i) noexcept {
  return (i >= 0 && i < TrajectorySlots::kMaxSlots) ? (1u << static_cast<unsigned>(i)) : 0u;
}

}  // namespace omav::flight
