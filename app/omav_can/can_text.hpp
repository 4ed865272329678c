#pragma once
// Text forms of CAN frames and DroneCAN messages for the omav_can bus tool (not real-time:
// these allocate and format strings).
//  Frames: cansend format "IIIIIIII#DDDD..." (8 hex digits of 29-bit id), candump -L log
//  lines "(1700000000.123456) vcan0 IIIIIIII#DDDD...", and candump's default
//  "  vcan0  IIIIIIII   [n]  DD DD ..." are accepted; cansend format is printed.
//  Messages: one line "TYPE node=N prio=P tid=T key=value ..." with TYPE esc-raw,
//  actuator-array, node-status, esc-status, actuator-status.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/dronecan/can_frame.hpp"
#include "drivers/dronecan/data_types.hpp"
#include "drivers/dronecan/messages.hpp"
#include "drivers/dronecan/reassembler.hpp"

namespace omav::can_tool {

namespace dc = omav::drivers::dronecan;

struct ParsedLine {
  dc::CanFrame frame;
  bool has_time{false};
  std::int64_t time_ns{0};
  std::string iface;
};

/// Parse one line; std::nullopt with *why for anything that is not a 29-bit data frame.
std::optional<ParsedLine> parse_frame_line(const std::string& line, std::string* why);
std::string format_frame(const dc::CanFrame& f);

/// Short name of a known data type ("esc-raw", ...) or the number.
std::string type_name(std::uint16_t type_id);
/// Decoded one-line description of a completed transfer; malformed payloads say so.
std::string describe_transfer(const dc::RxTransfer& t, bool* payload_ok);

/// Build a payload for TYPE from the tool's value arguments; throws std::invalid_argument
/// with a message naming the bad argument.
std::vector<std::uint8_t> encode_values(const std::string& type, const std::vector<std::string>& values,
                                        const dc::DataType** out_type);

/// Names of the reassembler counters that changed between a and b ("crc_error", ...).
std::vector<std::string> counter_changes(const dc::RxCounters& a, const dc::RxCounters& b);
std::string format_counters(const dc::RxCounters& c);

}  // namespace omav::can_tool
