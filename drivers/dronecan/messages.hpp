#pragma once
// DSDL encoders/decoders of the five message types in data_types.hpp. Encoders write the
// payload into a caller buffer and return its length in bytes (0 if the message is invalid or
// the buffer too small). Decoders return false for a payload of the wrong length or with
// out-of-range fields; the caller counts it as malformed. Tail-array optimisation (the last
// field of a top-level message, a dynamic array of elements ≥ 8 bits, carries no length
// prefix: the length follows from the payload size) applies to RawCommand and ArrayCommand.
// All functions: pure, noexcept, no heap, no string formatting.
#include <array>
#include <cstddef>
#include <cstdint>

namespace omav::drivers::dronecan {

inline constexpr int kRawCommandMax = 20;
inline constexpr std::int16_t kRawCommandMin = -8192;   // int14
inline constexpr std::int16_t kRawCommandMaxValue = 8191;
inline constexpr int kArrayCommandMax = 15;

struct RawCommand {
  int n{0};
  std::array<std::int16_t, kRawCommandMax> cmd{};  // saturated to int14 when encoded
};

enum class ActuatorCommandType : std::uint8_t { kUnitless = 0, kPosition = 1, kForce = 2, kSpeed = 3, kPwm = 4 };

struct ActuatorCommand {
  std::uint8_t actuator_id{0};
  std::uint8_t command_type{0};
  float command_value{0.0f};  // float16 on the wire
};

struct ArrayCommand {
  int n{0};
  std::array<ActuatorCommand, kArrayCommandMax> commands{};
};

enum class NodeHealth : std::uint8_t { kOk = 0, kWarning = 1, kError = 2, kCritical = 3 };
enum class NodeMode : std::uint8_t {
  kOperational = 0, kInitialization = 1, kMaintenance = 2, kSoftwareUpdate = 3, kOffline = 7
};

struct NodeStatus {
  std::uint32_t uptime_sec{0};
  std::uint8_t health{0};    // uint2
  std::uint8_t mode{0};      // uint3
  std::uint8_t sub_mode{0};  // uint3
  std::uint16_t vendor_specific_status_code{0};
};

struct EscStatus {
  std::uint32_t error_count{0};
  float voltage_V{0.0f};
  float current_A{0.0f};
  float temperature_K{0.0f};
  std::int32_t rpm{0};               // int18
  std::uint8_t power_rating_pct{0};  // uint7
  std::uint8_t esc_index{0};         // uint5
};

struct ActuatorStatus {
  std::uint8_t actuator_id{0};
  float position{0.0f};  // m or rad
  float force{0.0f};     // N or N·m
  float speed{0.0f};     // m/s or rad/s
  std::uint8_t power_rating_pct{127};  // uint7, 127 = unknown
};

std::size_t encode(const RawCommand& m, std::uint8_t* buf, std::size_t cap) noexcept;
std::size_t encode(const ArrayCommand& m, std::uint8_t* buf, std::size_t cap) noexcept;
std::size_t encode(const NodeStatus& m, std::uint8_t* buf, std::size_t cap) noexcept;
std::size_t encode(const EscStatus& m, std::uint8_t* buf, std::size_t cap) noexcept;
std::size_t encode(const ActuatorStatus& m, std::uint8_t* buf, std::size_t cap) noexcept;

bool decode(const std::uint8_t* p, std::size_t n, RawCommand& out) noexcept;
bool decode(const std::uint8_t* p, std::size_t n, ArrayCommand& out) noexcept;
bool decode(const std::uint8_t* p, std::size_t n, NodeStatus& out) noexcept;
bool decode(const std::uint8_t* p, std::size_t n, EscStatus& out) noexcept;
bool decode(const std::uint8_t* p, std::size_t n, ActuatorStatus& out) noexcept;

}  // namespace omav::drivers::dronecan
