#pragma once
// A classic CAN 2.0B data frame as the DroneCAN codec sees it: 29-bit extended id, up to 8
// data bytes and the time it was received (or is to be sent). Independent of any OS header,
// so the codec stays pure; drivers/socketcan converts to and from struct can_frame.
#include <array>
#include <cstdint>

namespace omav::drivers::dronecan {

inline constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFu;  // 29 bits

struct CanFrame {
  std::uint32_t id{0};                  // 29-bit extended identifier
  std::uint8_t dlc{0};                  // 0..8 data bytes
  std::array<std::uint8_t, 8> data{};
  std::int64_t stamp_ns{0};             // receive time (hal::Clock base), 0 if unknown
};

}  // namespace omav::drivers::dronecan
