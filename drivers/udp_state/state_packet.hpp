#pragma once
// Wire format of the state stream from the CAN plant emulator (app/can_plant_emulator) to
// omav_fc's state input over a loopback UDP socket (one datagram per
// sample, newest wins). 128 bytes, little-endian, no padding:
//   off  size  field
//     0     4  magic  "OMST" (0x4F 0x4D 0x53 0x54)
//     4     2  version = 1
//     6     2  reserved (0)
//     8     4  seq      (uint32, increments per sample)
//    12     4  flags    (bit 0: valid)
//    16     8  stamp_ns (int64, CLOCK_MONOTONIC of the sender = time the state was valid)
//    24    24  p_W_m      [3] float64 (world position)
//    48    24  v_B_m_s    [3] float64 (body-frame velocity)
//    72    32  q_WB       [4] float64 (w, x, y, z; Hamilton, body to world)
//   104    24  w_B_rad_s  [3] float64 (body angular rate)
// Pure, noexcept, no heap.
#include <cstddef>
#include <cstdint>

#include "hal/state_input.hpp"

namespace omav::drivers::udp_state {

inline constexpr std::size_t kStatePacketBytes = 128;
inline constexpr std::uint16_t kStatePacketVersion = 1;

void encode_state(const hal::StateMeasurement& m, std::uint8_t (&out)[kStatePacketBytes]) noexcept;
/// False for a wrong size, magic or version; numbers as sent (NaN/inf pass: check them).
bool decode_state_fields(const std::uint8_t* p, std::size_t n, hal::StateMeasurement& out) noexcept;
/// decode_state_fields(), and false for any non-finite number.
bool decode_state(const std::uint8_t* p, std::size_t n, hal::StateMeasurement& out) noexcept;

}  // namespace omav::drivers::udp_state
