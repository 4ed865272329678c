#pragma once
// The operator command grammar (issue 12 items 4-5; docs/operator-protocol.md): one line of
// text <-> flight::OperatorCommand, and the text of a flight::CommandReply. The same words
// serve omav_ctl (over the Unix socket) and mission files (app/ops/mission_file.hpp):
//   arm | disarm | takeoff [Z_M] | land | hold | goto X_M Y_M Z_M [YAW_RAD | QW QX QY QZ] |
//   track FILE | kill | status
// Words are separated by spaces or tabs; verbs are lower case; numbers are decimal
// (std::from_chars, locale independent; an optional leading '+'), finite; a trailing '\r' is
// ignored; any other control character is refused. FILE is one word (no whitespace).
// Not real-time code: parse and format allocate (std::string); they run in the operator
// server's thread, in omav_ctl and when a mission file is loaded, never in a real-time thread.
#include <string>
#include <string_view>

#include "app/flight/operator_command.hpp"

namespace omav::ops {

/// goto QW QX QY QZ: a quaternion whose norm is within 1 ± kQuatNormTolerance is normalised;
/// beyond it the command is refused (a typo, not rounding: 4 typed decimals give < 1e-4).
inline constexpr double kQuatNormTolerance = 1e-3;
/// track FILE: the longest path the command carries (OperatorCommand::track_file, NUL ends it).
inline constexpr std::size_t kMaxTrackFileBytes = sizeof(flight::OperatorCommand::track_file) - 1;

/// Why a line is not a command. Syntax errors (kEmpty .. kNotANumber) go on the wire as
/// `malformed`; value errors (kNotFinite .. kPathTooLong) as `bad_argument`.
enum class CommandTextError : std::uint8_t {
  kNone = 0,
  kEmpty,               // no word at all
  kUnknownVerb,         // not one of the words above
  kArgumentCount,       // too few / too many arguments for the verb
  kNotANumber,          // an argument that must be a number is not one
  kControlCharacter,    // a byte < 0x20 other than tab (or DEL) in the line
  kNotFinite,           // inf / nan
  kOutOfRange,          // takeoff Z_M <= 0
  kNotUnitQuaternion,   // | |q| - 1 | > kQuatNormTolerance
  kPathTooLong,         // track FILE longer than kMaxTrackFileBytes
};

struct ParsedCommand {
  flight::OperatorCommand command;      // valid when error == kNone (id 0, track_slot -1)
  CommandTextError error{CommandTextError::kNone};
  std::string message;                  // e.g. "goto: argument 2 (Y_M) 'abc' is not a number"
  bool ok() const noexcept { return error == CommandTextError::kNone; }
};

/// Parse one command line (without or with its '\n'). Never throws.
ParsedCommand parse_command(std::string_view line);

/// The canonical text of a command (numbers with 17 significant digits): parse_command of it
/// gives the same command back. For logs and for omav_ctl's request line.
std::string command_text(const flight::OperatorCommand& c);

/// Stable names (on the wire, in logs): "arm", ..., "status"; "none" for kNone.
const char* to_string(flight::OperatorVerb v) noexcept;
/// "none", "invalid_in_mode", "prearm_failed", "bad_argument", "busy", "infeasible".
const char* to_string(flight::CommandRefusal r) noexcept;
/// "keep", "yaw", "quaternion".
const char* to_string(flight::OperatorCommand::GotoAttitude a) noexcept;
/// "none", "empty", "unknown_verb", "argument_count", "not_a_number", "control_character",
/// "not_finite", "out_of_range", "not_unit_quaternion", "path_too_long".
const char* to_string(CommandTextError e) noexcept;
/// The verb named `word` (exactly as to_string spells it); false if none.
bool verb_from_string(std::string_view word, flight::OperatorVerb* out) noexcept;
/// The refusal named `word` ("none" included); false if none.
bool refusal_from_string(std::string_view word, flight::CommandRefusal* out) noexcept;

/// Refusal names of the transport (not CommandRefusal: the command never reached the flight
/// step). A parse error of a command line is kMalformed or flight's bad_argument (see
/// CommandTextError).
namespace wire {
inline constexpr const char* kMalformed = "malformed";            // the line does not parse
inline constexpr const char* kLineTooLong = "line_too_long";      // longer than max_line_bytes
inline constexpr const char* kTooManyClients = "too_many_clients";
inline constexpr const char* kTimeout = "timeout";                // no complete line in time
inline constexpr const char* kUnavailable = "unavailable";        // no handler / handler failed
}  // namespace wire

/// The wire reason of a parse error: "malformed" or "bad_argument".
const char* wire_reason(CommandTextError e) noexcept;

/// The reply line (no '\n'):
///   accepted VERB id=ID[: DETAIL]
///   refused: REASON: DETAIL[ (prearm_failures=0xBITS)]
/// REASON is to_string(reply.refusal); an empty detail becomes the reason's description.
std::string reply_text(const flight::CommandReply& reply);
/// "refused: REASON: DETAIL" for a transport reason (wire::...) or a parse error.
std::string refusal_text(std::string_view reason, std::string_view detail);

/// The first line of a reply, classified (omav_ctl's exit code).
enum class ReplyKind : std::uint8_t { kAccepted, kRefused, kNotAReply };
struct ReplyLine {
  ReplyKind kind{ReplyKind::kNotAReply};
  std::string reason;  // refused: the reason name
};
ReplyLine classify_reply(std::string_view first_line);

}  // namespace omav::ops
