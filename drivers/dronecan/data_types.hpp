#pragma once
// The DroneCAN data types omav speaks: fixed id, data type signature (the CRC-64-WE of the
// normalised DSDL definition, as published with the standard uavcan.* DSDL set) and the
// maximum serialized payload in bytes. Signatures seed the multi-frame transfer CRC.
#include <cstddef>
#include <cstdint>

namespace omav::drivers::dronecan {

struct DataType {
  std::uint16_t id;
  std::uint64_t signature;
  std::size_t max_payload_bytes;
  const char* name;
};

// uavcan.equipment.esc.RawCommand: int14[<=20] cmd (tail array: 20*14 bits = 35 bytes).
inline constexpr DataType kEscRawCommand{1030, 0x217F5C87D7EC951DULL, 35,
                                         "uavcan.equipment.esc.RawCommand"};
// uavcan.equipment.actuator.ArrayCommand: Command[<=15] commands, Command = uint8 actuator_id,
// uint8 command_type, float16 command_value (tail array: 15*4 = 60 bytes).
inline constexpr DataType kActuatorArrayCommand{1010, 0xD8A7486238EC3AF3ULL, 60,
                                                "uavcan.equipment.actuator.ArrayCommand"};
// uavcan.protocol.NodeStatus: uint32 uptime_sec, uint2 health, uint3 mode, uint3 sub_mode,
// uint16 vendor_specific_status_code (56 bits = 7 bytes: always a single frame).
inline constexpr DataType kNodeStatus{341, 0x0F0868D0C1A7C6F1ULL, 7, "uavcan.protocol.NodeStatus"};
// uavcan.equipment.esc.Status: uint32 error_count, float16 voltage, float16 current, float16
// temperature, int18 rpm, uint7 power_rating_pct, uint5 esc_index (110 bits = 14 bytes).
inline constexpr DataType kEscStatus{1034, 0xA9AF28AEA2FBB254ULL, 14, "uavcan.equipment.esc.Status"};
// uavcan.equipment.actuator.Status: uint8 actuator_id, float16 position, float16 force,
// float16 speed, void1, uint7 power_rating_pct (64 bits = 8 bytes).
inline constexpr DataType kActuatorStatus{1011, 0x5E9BBA44FAF1EA04ULL, 8,
                                          "uavcan.equipment.actuator.Status"};

inline constexpr DataType kAllDataTypes[] = {kEscRawCommand, kActuatorArrayCommand, kNodeStatus,
                                             kEscStatus, kActuatorStatus};
inline constexpr std::size_t kMaxPayloadBytes = 64;  // ≥ every max_payload_bytes above

/// The known type with this id, or nullptr.
constexpr const DataType* find_data_type(std::uint16_t id) noexcept {
  for (const DataType& t : kAllDataTypes)
    if (t.id == id) return &t;
  return nullptr;
}

}  // namespace omav::drivers::dronecan
