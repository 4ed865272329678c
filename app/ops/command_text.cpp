#include "app/ops/command_text.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace omav::ops {

using flight::CommandRefusal;
using flight::OperatorCommand;
using flight::OperatorVerb;
using GotoAttitude = flight::OperatorCommand::GotoAttitude;

namespace {

struct VerbName {
  OperatorVerb verb;
  const char* name;
  const char* usage;
};
constexpr VerbName kVerbs[] = {
    {OperatorVerb::kArm, "arm", "arm"},
    {OperatorVerb::kDisarm, "disarm", "disarm"},
    {OperatorVerb::kTakeoff, "takeoff", "takeoff [Z_M]"},
    {OperatorVerb::kLand, "land", "land"},
    {OperatorVerb::kHold, "hold", "hold"},
    {OperatorVerb::kGoto, "goto", "goto X_M Y_M Z_M [YAW_RAD | QW QX QY QZ]"},
    {OperatorVerb::kTrack, "track", "track FILE"},
    {OperatorVerb::kKill, "kill", "kill"},
    {OperatorVerb::kStatus, "status", "status"},
};
constexpr const char* kVerbList = "arm, disarm, takeoff, land, hold, goto, track, kill, status";

struct RefusalName {
  CommandRefusal refusal;
  const char* name;
  const char* description;
};
constexpr RefusalName kRefusals[] = {
    {CommandRefusal::kNone, "none", "accepted"},
    {CommandRefusal::kInvalidInMode, "invalid_in_mode", "not allowed in the current mode"},
    {CommandRefusal::kPrearmFailed, "prearm_failed", "a pre-arm check failed"},
    {CommandRefusal::kBadArgument, "bad_argument", "an argument is out of range"},
    {CommandRefusal::kBusy, "busy", "a command is still being processed"},
    {CommandRefusal::kInfeasible, "infeasible", "the reference would leave the NMPC bounds"},
};

ParsedCommand fail(CommandTextError e, std::string message) {
  ParsedCommand p;
  p.error = e;
  p.message = std::move(message);
  return p;
}

std::string quoted(std::string_view s) { return "'" + std::string(s) + "'"; }

// Strict decimal number: the whole word, optional leading '+'; inf/nan parse (then refused as
// not finite, with their own message).
// `out_of_range`: a whole decimal number a double cannot hold (1e400, 1e-400).
bool to_number(std::string_view w, double* out, bool* out_of_range) {
  *out_of_range = false;
  if (!w.empty() && w.front() == '+') {
    w.remove_prefix(1);
    if (!w.empty() && w.front() == '-') return false;  // "+-1"
  }
  if (w.empty()) return false;
  const auto r = std::from_chars(w.data(), w.data() + w.size(), *out, std::chars_format::general);
  *out_of_range = r.ec == std::errc::result_out_of_range && r.ptr == w.data() + w.size();
  return r.ec == std::errc() && r.ptr == w.data() + w.size();
}

// The numeric arguments args[0..n) named by `names`; false (with `err` set) on the first bad one.
bool numbers(const VerbName& v, const std::vector<std::string_view>& args, const char* const* names,
             double* out, ParsedCommand* err) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string what = std::string(v.name) + ": argument " + std::to_string(i + 1) + " (" + names[i] +
                             ") " + quoted(args[i]);
    bool out_of_range = false;
    if (!to_number(args[i], &out[i], &out_of_range)) {
      *err = fail(CommandTextError::kNotANumber,
                  what + (out_of_range ? " is beyond the range of a double (magnitude above 1.8e308 or below 4.9e-324)"
                                       : " is not a number") +
                      " (usage: " + v.usage + ")");
      return false;
    }
    if (!std::isfinite(out[i])) {
      *err = fail(CommandTextError::kNotFinite, what + " is not finite");
      return false;
    }
  }
  return true;
}

std::string count_error(const VerbName& v, const char* expected, std::size_t got) {
  return std::string(v.name) + ": expected " + expected + " (usage: " + v.usage + "), got " +
         std::to_string(got);
}

std::string g17(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

}  // namespace

const char* to_string(OperatorVerb v) noexcept {
  for (const auto& n : kVerbs)
    if (n.verb == v) return n.name;
  return "none";
}

const char* to_string(CommandRefusal r) noexcept {
  for (const auto& n : kRefusals)
    if (n.refusal == r) return n.name;
  return "unknown";
}

const char* to_string(GotoAttitude a) noexcept {
  switch (a) {
    case GotoAttitude::kKeep: return "keep";
    case GotoAttitude::kYaw: return "yaw";
    case GotoAttitude::kQuaternion: return "quaternion";
  }
  return "unknown";
}

const char* to_string(CommandTextError e) noexcept {
  switch (e) {
    case CommandTextError::kNone: return "none";
    case CommandTextError::kEmpty: return "empty";
    case CommandTextError::kUnknownVerb: return "unknown_verb";
    case CommandTextError::kArgumentCount: return "argument_count";
    case CommandTextError::kNotANumber: return "not_a_number";
    case CommandTextError::kControlCharacter: return "control_character";
    case CommandTextError::kNotFinite: return "not_finite";
    case CommandTextError::kOutOfRange: return "out_of_range";
    case CommandTextError::kNotUnitQuaternion: return "not_unit_quaternion";
    case CommandTextError::kPathTooLong: return "path_too_long";
  }
  return "unknown";
}

bool verb_from_string(std::string_view word, OperatorVerb* out) noexcept {
  for (const auto& n : kVerbs)
    if (word == n.name) {
      *out = n.verb;
      return true;
    }
  return false;
}

bool refusal_from_string(std::string_view word, CommandRefusal* out) noexcept {
  for (const auto& n : kRefusals)
    if (word == n.name) {
      *out = n.refusal;
      return true;
    }
  return false;
}

const char* wire_reason(CommandTextError e) noexcept {
  switch (e) {
    case CommandTextError::kNotFinite:
    case CommandTextError::kOutOfRange:
    case CommandTextError::kNotUnitQuaternion:
    case CommandTextError::kPathTooLong:
      return to_string(CommandRefusal::kBadArgument);
    default:
      return wire::kMalformed;
  }
}

ParsedCommand parse_command(std::string_view line) {
  if (!line.empty() && line.back() == '\n') line.remove_suffix(1);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  for (std::size_t i = 0; i < line.size(); ++i) {
    const auto c = static_cast<unsigned char>(line[i]);
    if ((c < 0x20 && c != '\t') || c == 0x7F) {
      char b[8];
      std::snprintf(b, sizeof b, "0x%02X", c);
      return fail(CommandTextError::kControlCharacter,
                  std::string("control character ") + b + " at byte " + std::to_string(i + 1) +
                      " (a command is one line of printable text)");
    }
  }
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b) words.push_back(line.substr(b, i - b));
  }
  if (words.empty()) return fail(CommandTextError::kEmpty, std::string("empty command (expected one of: ") + kVerbList + ")");

  const VerbName* v = nullptr;
  for (const auto& n : kVerbs)
    if (words[0] == n.name) v = &n;
  if (v == nullptr) {
    std::string lower(words[0]);
    for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    OperatorVerb dummy{};
    const bool case_only = verb_from_string(lower, &dummy);
    return fail(CommandTextError::kUnknownVerb,
                "unknown command " + quoted(words[0]) +
                    (case_only ? " (commands are lower case: " + lower + ")"
                               : std::string(" (expected one of: ") + kVerbList + ")"));
  }
  const std::vector<std::string_view> args(words.begin() + 1, words.end());
  ParsedCommand out;
  OperatorCommand& c = out.command;
  c.verb = v->verb;
  switch (v->verb) {
    case OperatorVerb::kTakeoff: {
      if (args.size() > 1) return fail(CommandTextError::kArgumentCount, count_error(*v, "0 or 1 argument", args.size()));
      if (args.size() == 1) {
        static const char* const names[] = {"Z_M"};
        double z = 0.0;
        if (!numbers(*v, args, names, &z, &out)) return out;
        if (!(z > 0.0))
          return fail(CommandTextError::kOutOfRange,
                      "takeoff: Z_M must be > 0 m (height above the start pose), got " + std::string(args[0]));
        c.takeoff_height_m = z;
      }
      return out;
    }
    case OperatorVerb::kGoto: {
      if (args.size() != 3 && args.size() != 4 && args.size() != 7)
        return fail(CommandTextError::kArgumentCount, count_error(*v, "3, 4 or 7 numbers", args.size()));
      static const char* const n4[] = {"X_M", "Y_M", "Z_M", "YAW_RAD"};
      static const char* const n7[] = {"X_M", "Y_M", "Z_M", "QW", "QX", "QY", "QZ"};
      double x[7] = {};
      if (!numbers(*v, args, args.size() == 7 ? n7 : n4, x, &out)) return out;
      c.goto_p_W_m = Vec3(x[0], x[1], x[2]);
      if (args.size() == 4) {
        c.goto_attitude = GotoAttitude::kYaw;
        c.goto_yaw_rad = x[3];
      } else if (args.size() == 7) {
        const double norm = std::sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]);
        if (!(std::fabs(norm - 1.0) <= kQuatNormTolerance)) {
          char b[160];
          std::snprintf(b, sizeof b,
                        "goto: quaternion QW QX QY QZ has norm %.6g, expected a unit quaternion (norm 1 within "
                        "%g; it is normalised within that)",
                        norm, kQuatNormTolerance);
          return fail(CommandTextError::kNotUnitQuaternion, b);
        }
        c.goto_attitude = GotoAttitude::kQuaternion;
        c.goto_q_WB = Quat(x[3] / norm, x[4] / norm, x[5] / norm, x[6] / norm);
      }
      return out;
    }
    case OperatorVerb::kTrack: {
      if (args.size() != 1)
        return fail(CommandTextError::kArgumentCount,
                    count_error(*v, "1 argument", args.size()) +
                        (args.size() > 1 ? " (FILE is one word: a path with spaces or tabs cannot be given)" : ""));
      if (args[0].size() > kMaxTrackFileBytes)
        return fail(CommandTextError::kPathTooLong, "track: FILE is " + std::to_string(args[0].size()) +
                                                        " bytes long, at most " +
                                                        std::to_string(kMaxTrackFileBytes) + " fit");
      std::memcpy(c.track_file, args[0].data(), args[0].size());
      c.track_file[args[0].size()] = '\0';
      return out;
    }
    default:
      if (!args.empty()) return fail(CommandTextError::kArgumentCount, count_error(*v, "no argument", args.size()));
      return out;
  }
}

std::string command_text(const OperatorCommand& c) {
  std::string s = to_string(c.verb);
  switch (c.verb) {
    case OperatorVerb::kTakeoff:
      if (!std::isnan(c.takeoff_height_m)) s += " " + g17(c.takeoff_height_m);
      break;
    case OperatorVerb::kGoto:
      s += " " + g17(c.goto_p_W_m.x()) + " " + g17(c.goto_p_W_m.y()) + " " + g17(c.goto_p_W_m.z());
      if (c.goto_attitude == GotoAttitude::kYaw) s += " " + g17(c.goto_yaw_rad);
      if (c.goto_attitude == GotoAttitude::kQuaternion)
        s += " " + g17(c.goto_q_WB.w()) + " " + g17(c.goto_q_WB.x()) + " " + g17(c.goto_q_WB.y()) + " " +
             g17(c.goto_q_WB.z());
      break;
    case OperatorVerb::kTrack:
      s += " ";
      s += c.track_file;
      break;
    default:
      break;
  }
  return s;
}

std::string refusal_text(std::string_view reason, std::string_view detail) {
  return "refused: " + std::string(reason) + ": " + std::string(detail);
}

std::string reply_text(const flight::CommandReply& r) {
  const std::size_t n = strnlen(r.detail, sizeof r.detail);
  const std::string detail(r.detail, n);
  if (r.accepted())
    return std::string("accepted ") + to_string(r.verb) + " id=" + std::to_string(r.id) +
           (detail.empty() ? "" : ": " + detail);
  std::string why = detail;
  if (why.empty())
    for (const auto& k : kRefusals)
      if (k.refusal == r.refusal) why = k.description;
  if (why.empty()) why = "refused";
  std::string s = refusal_text(to_string(r.refusal), why);
  if (r.prearm_failures != 0) {
    char b[48];
    std::snprintf(b, sizeof b, " (prearm_failures=0x%X)", r.prearm_failures);
    s += b;
  }
  return s;
}

ReplyLine classify_reply(std::string_view line) {
  ReplyLine out;
  if (line.rfind("accepted ", 0) == 0) {
    out.kind = ReplyKind::kAccepted;
  } else if (line.rfind("refused: ", 0) == 0) {
    const std::string_view rest = line.substr(9);
    const std::size_t colon = rest.find(": ");
    const std::string_view reason = rest.substr(0, colon);
    bool word = !reason.empty() && colon != std::string_view::npos;
    for (char ch : reason) word = word && ((ch >= 'a' && ch <= 'z') || ch == '_');
    if (word) {
      out.kind = ReplyKind::kRefused;
      out.reason = std::string(reason);
    }
  }
  return out;
}

}  // namespace omav::ops
