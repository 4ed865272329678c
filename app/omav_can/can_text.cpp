#include "app/omav_can/can_text.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace omav::can_tool {

namespace {

int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool parse_cansend(const std::string& s, dc::CanFrame& f, std::string* why) {
  const auto hash = s.find('#');
  if (hash == std::string::npos) {
    *why = "no '#'";
    return false;
  }
  const std::string id = s.substr(0, hash);
  std::string data = s.substr(hash + 1);
  if (id.size() != 8) {
    *why = "id must be 8 hex digits (29-bit extended), got '" + id + "'";
    return false;
  }
  std::uint32_t v = 0;
  for (char c : id) {
    const int h = hexval(c);
    if (h < 0) {
      *why = "bad hex in id '" + id + "'";
      return false;
    }
    v = (v << 4) | static_cast<std::uint32_t>(h);
  }
  if (v > dc::kExtendedIdMask) {
    *why = "id beyond 29 bits";
    return false;
  }
  if (!data.empty() && data[0] == 'R') {
    *why = "remote frame";
    return false;
  }
  std::string clean;
  for (char c : data)
    if (c != '.') clean += c;
  if (clean.size() % 2 != 0 || clean.size() > 16) {
    *why = "data must be 0..8 whole hex bytes";
    return false;
  }
  f = dc::CanFrame{};
  f.id = v;
  f.dlc = static_cast<std::uint8_t>(clean.size() / 2);
  for (std::size_t i = 0; i < f.dlc; ++i) {
    const int hi = hexval(clean[2 * i]), lo = hexval(clean[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      *why = "bad hex in data";
      return false;
    }
    f.data[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return true;
}

std::vector<std::string> split_ws(const std::string& s) {
  std::istringstream is(s);
  std::vector<std::string> out;
  std::string w;
  while (is >> w) out.push_back(w);
  return out;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

const char* command_type_name(std::uint8_t t) {
  switch (t) {
    case 0: return "unitless";
    case 1: return "position";
    case 2: return "force";
    case 3: return "speed";
    case 4: return "pwm";
    default: return nullptr;
  }
}
const char* health_name(std::uint8_t h) {
  static const char* n[] = {"ok", "warning", "error", "critical"};
  return h < 4 ? n[h] : "?";
}
const char* mode_name(std::uint8_t m) {
  switch (m) {
    case 0: return "operational";
    case 1: return "initialization";
    case 2: return "maintenance";
    case 3: return "software_update";
    case 7: return "offline";
    default: return nullptr;
  }
}

long long to_int(const std::string& s, long long lo, long long hi, const std::string& what) {
  std::size_t pos = 0;
  long long v = 0;
  try {
    v = std::stoll(s, &pos, 0);
  } catch (const std::exception&) {
    throw std::invalid_argument(what + ": expected an integer, got '" + s + "'");
  }
  if (pos != s.size()) throw std::invalid_argument(what + ": expected an integer, got '" + s + "'");
  if (v < lo || v > hi)
    throw std::invalid_argument(what + ": " + s + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

// A float16 field: a finite number within ±65504 (the binary16 range); anything else (1e300,
// 70000, inf, nan) is an error naming the field rather than silently saturated, sent as inf or
// as NaN. nan_ok: the field's DSDL says NaN means "unknown" (actuator.Status): nan and -nan
// are accepted (0x7FFF / 0xFFFF on the wire).
float to_float16(const std::string& s, const std::string& what, bool nan_ok = false) {
  const std::string range =
      std::string("a finite number in [-65504, 65504] (float16)") + (nan_ok ? " or nan (unknown)" : "");
  char* end = nullptr;
  // strtod: overflow gives ±HUGE_VAL (caught by the range check), underflow a tiny value
  // (float16 0, which is right).
  const double v = s.empty() || std::isspace(static_cast<unsigned char>(s[0])) ? 0.0 : std::strtod(s.c_str(), &end);
  if (end == nullptr || end == s.c_str() || *end != '\0')
    throw std::invalid_argument(what + ": expected " + range + ", got '" + s + "'");
  if (nan_ok && std::isnan(v)) return static_cast<float>(v);
  if (!(std::fabs(v) <= 65504.0)) throw std::invalid_argument(what + ": " + s + " is outside " + range);
  return static_cast<float>(v);
}

long long name_or_int(const std::string& s, const char* (*namer)(std::uint8_t), int max, const std::string& what) {
  for (int i = 0; i <= max; ++i) {
    const char* n = namer(static_cast<std::uint8_t>(i));
    if (n != nullptr && s == n) return i;
  }
  return to_int(s, 0, max, what);
}

// key=value list into a map-like vector; every key must be in `allowed`.
std::vector<std::pair<std::string, std::string>> kv(const std::vector<std::string>& values,
                                                    const std::vector<std::string>& allowed) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& v : values) {
    const auto eq = v.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("expected field=value, got '" + v + "'");
    const std::string k = v.substr(0, eq);
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k;
    if (!ok) {
      std::string list;
      for (const auto& a : allowed) list += " " + a;
      throw std::invalid_argument("unknown field '" + k + "' (fields:" + list + ")");
    }
    out.emplace_back(k, v.substr(eq + 1));
  }
  return out;
}

// "SEC[.FRAC]" (decimal digits only, FRAC 1..9 digits) -> ns, exactly; false with *why for
// anything else, including more than 9 fraction digits and a time beyond int64 ns (~292 years).
bool parse_stamp(const std::string& t, std::int64_t& ns, std::string* why) {
  const auto dot = t.find('.');
  const std::string sec = t.substr(0, dot);
  const std::string frac = dot == std::string::npos ? "" : t.substr(dot + 1);
  const auto digits = [](const std::string& d) {
    return !d.empty() && d.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(sec) || (dot != std::string::npos && !digits(frac))) {
    *why = "expected SECONDS[.FRACTION] in decimal digits";
    return false;
  }
  if (frac.size() > 9) {
    *why = "more than 9 fraction digits (finer than 1 ns)";
    return false;
  }
  constexpr std::int64_t kMaxSec = 9'223'372'035;  // (INT64_MAX - 999999999) / 1e9, rounded down
  std::int64_t s = 0;
  for (char c : sec) {
    s = s * 10 + (c - '0');
    if (s > kMaxSec) {
      *why = "seconds beyond " + std::to_string(kMaxSec) + " (int64 nanoseconds)";
      return false;
    }
  }
  std::int64_t f = 0;
  for (std::size_t k = 0; k < 9; ++k) f = f * 10 + (k < frac.size() ? frac[k] - '0' : 0);
  ns = s * 1'000'000'000 + f;
  return true;
}

}  // namespace

std::optional<ParsedLine> parse_frame_line(const std::string& line, std::string* why) {
  std::string dummy;
  if (why == nullptr) why = &dummy;
  const auto w = split_ws(line);
  ParsedLine p;
  if (w.empty()) {
    *why = "empty line";
    return std::nullopt;
  }
  std::size_t i = 0;
  if (w[0].front() == '(') {  // candump -L: (sec.usec) iface frame
    std::string bad;
    if (w[0].size() < 2 || w[0].back() != ')')
      bad = "no closing ')'";
    else
      (void)parse_stamp(w[0].substr(1, w[0].size() - 2), p.time_ns, &bad);
    if (!bad.empty()) {
      *why = "bad timestamp '" + w[0] + "': " + bad;
      return std::nullopt;
    }
    p.has_time = true;
    i = 1;
  }
  if (i < w.size() && w[i].find('#') == std::string::npos && i + 1 < w.size()) p.iface = w[i++];
  if (i >= w.size()) {
    *why = "no frame";
    return std::nullopt;
  }
  if (w[i].find('#') != std::string::npos) {
    if (!parse_cansend(w[i], p.frame, why)) return std::nullopt;
    return p;
  }
  // candump default: ID [n] DD DD ...
  if (i + 1 < w.size() && w[i + 1].size() >= 3 && w[i + 1].front() == '[') {
    std::string s = w[i] + "#";
    for (std::size_t k = i + 2; k < w.size(); ++k) s += w[k];
    if (!parse_cansend(s, p.frame, why)) return std::nullopt;
    return p;
  }
  *why = "not a frame: '" + line + "'";
  return std::nullopt;
}

std::string format_frame(const dc::CanFrame& f) {
  char b[40];
  int n = std::snprintf(b, sizeof b, "%08X#", static_cast<unsigned>(f.id & dc::kExtendedIdMask));
  for (std::size_t i = 0; i < f.dlc && i < 8; ++i)
    n += std::snprintf(b + n, sizeof b - static_cast<std::size_t>(n), "%02X", f.data[i]);
  return std::string(b, static_cast<std::size_t>(n));
}

std::string type_name(std::uint16_t id) {
  switch (id) {
    case dc::kEscRawCommand.id: return "esc-raw";
    case dc::kActuatorArrayCommand.id: return "actuator-array";
    case dc::kNodeStatus.id: return "node-status";
    case dc::kEscStatus.id: return "esc-status";
    case dc::kActuatorStatus.id: return "actuator-status";
    default: return std::to_string(id);
  }
}

std::string describe_transfer(const dc::RxTransfer& t, bool* payload_ok) {
  std::ostringstream o;
  o << type_name(t.type->id) << " node=" << int(t.source_node) << " prio=" << int(t.priority)
    << " tid=" << int(t.transfer_id);
  bool ok = false;
  switch (t.type->id) {
    case dc::kEscRawCommand.id: {
      dc::RawCommand m;
      if ((ok = dc::decode(t.payload, t.length, m))) {
        o << " n=" << m.n << " cmd=";
        for (int i = 0; i < m.n; ++i) o << (i ? "," : "") << m.cmd[static_cast<std::size_t>(i)];
      }
      break;
    }
    case dc::kActuatorArrayCommand.id: {
      dc::ArrayCommand m;
      if ((ok = dc::decode(t.payload, t.length, m))) {
        o << " n=" << m.n << " cmds=";
        for (int i = 0; i < m.n; ++i) {
          const auto& c = m.commands[static_cast<std::size_t>(i)];
          const char* tn = command_type_name(c.command_type);
          o << (i ? "," : "") << int(c.actuator_id) << ":" << (tn ? tn : std::to_string(c.command_type))
            << ":" << num(static_cast<double>(c.command_value));
        }
      }
      break;
    }
    case dc::kNodeStatus.id: {
      dc::NodeStatus m;
      if ((ok = dc::decode(t.payload, t.length, m))) {
        const char* mn = mode_name(m.mode);
        o << " uptime=" << m.uptime_sec << " health=" << health_name(m.health)
          << " mode=" << (mn ? mn : std::to_string(m.mode)) << " sub_mode=" << int(m.sub_mode)
          << " vendor=" << m.vendor_specific_status_code;
      }
      break;
    }
    case dc::kEscStatus.id: {
      dc::EscStatus m;
      if ((ok = dc::decode(t.payload, t.length, m))) {
        o << " error_count=" << m.error_count << " voltage=" << num(double(m.voltage_V))
          << " current=" << num(double(m.current_A)) << " temperature=" << num(double(m.temperature_K))
          << " rpm=" << m.rpm << " power=" << int(m.power_rating_pct) << " index=" << int(m.esc_index);
      }
      break;
    }
    case dc::kActuatorStatus.id: {
      dc::ActuatorStatus m;
      if ((ok = dc::decode(t.payload, t.length, m))) {
        o << " id=" << int(m.actuator_id) << " position=" << num(double(m.position))
          << " force=" << num(double(m.force)) << " speed=" << num(double(m.speed))
          << " power=" << int(m.power_rating_pct);
      }
      break;
    }
    default: break;
  }
  if (!ok) o << " MALFORMED payload of " << t.length << " bytes";
  if (payload_ok != nullptr) *payload_ok = ok;
  return o.str();
}

std::vector<std::uint8_t> encode_values(const std::string& type, const std::vector<std::string>& values,
                                        const dc::DataType** out_type) {
  std::vector<std::uint8_t> buf(dc::kMaxPayloadBytes);
  std::size_t n = 0;
  if (type == "esc-raw") {
    dc::RawCommand m;
    if (values.size() > static_cast<std::size_t>(dc::kRawCommandMax))
      throw std::invalid_argument("esc-raw: at most 20 values");
    m.n = static_cast<int>(values.size());
    for (std::size_t i = 0; i < values.size(); ++i)
      m.cmd[i] = static_cast<std::int16_t>(to_int(values[i], -8192, 8191, "esc-raw value " + std::to_string(i)));
    n = dc::encode(m, buf.data(), buf.size());
    *out_type = &dc::kEscRawCommand;
  } else if (type == "actuator-array") {
    dc::ArrayCommand m;
    if (values.size() > static_cast<std::size_t>(dc::kArrayCommandMax))
      throw std::invalid_argument("actuator-array: at most 15 commands");
    m.n = static_cast<int>(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      const auto& v = values[i];
      const auto a = v.find(':'), b = v.find(':', a == std::string::npos ? a : a + 1);
      if (a == std::string::npos || b == std::string::npos)
        throw std::invalid_argument("actuator-array: expected ID:TYPE:VALUE, got '" + v + "'");
      auto& c = m.commands[i];
      c.actuator_id = static_cast<std::uint8_t>(to_int(v.substr(0, a), 0, 255, "actuator id"));
      c.command_type = static_cast<std::uint8_t>(
          name_or_int(v.substr(a + 1, b - a - 1), command_type_name, 255, "command type"));
      c.command_value = to_float16(v.substr(b + 1), "actuator-array command " + std::to_string(i) + " value");
    }
    n = dc::encode(m, buf.data(), buf.size());
    *out_type = &dc::kActuatorArrayCommand;
  } else if (type == "node-status") {
    if (values.size() != 4) throw std::invalid_argument("node-status: expected UPTIME HEALTH MODE VENDOR");
    dc::NodeStatus m;
    m.uptime_sec = static_cast<std::uint32_t>(to_int(values[0], 0, 0xFFFFFFFFll, "uptime"));
    m.health = static_cast<std::uint8_t>(name_or_int(values[1], health_name, 3, "health"));
    m.mode = static_cast<std::uint8_t>(name_or_int(values[2], mode_name, 7, "mode"));
    m.vendor_specific_status_code = static_cast<std::uint16_t>(to_int(values[3], 0, 0xFFFF, "vendor"));
    n = dc::encode(m, buf.data(), buf.size());
    *out_type = &dc::kNodeStatus;
  } else if (type == "esc-status") {
    dc::EscStatus m;
    for (const auto& [k, v] : kv(values, {"error_count", "voltage", "current", "temperature", "rpm", "power", "index"})) {
      if (k == "error_count") m.error_count = static_cast<std::uint32_t>(to_int(v, 0, 0xFFFFFFFFll, k));
      else if (k == "voltage") m.voltage_V = to_float16(v, "esc-status " + k);
      else if (k == "current") m.current_A = to_float16(v, "esc-status " + k);
      else if (k == "temperature") m.temperature_K = to_float16(v, "esc-status " + k);
      else if (k == "rpm") m.rpm = static_cast<std::int32_t>(to_int(v, -131072, 131071, k));
      else if (k == "power") m.power_rating_pct = static_cast<std::uint8_t>(to_int(v, 0, 127, k));
      else m.esc_index = static_cast<std::uint8_t>(to_int(v, 0, 31, k));
    }
    n = dc::encode(m, buf.data(), buf.size());
    *out_type = &dc::kEscStatus;
  } else if (type == "actuator-status") {
    dc::ActuatorStatus m;
    for (const auto& [k, v] : kv(values, {"id", "position", "force", "speed", "power"})) {
      if (k == "id") m.actuator_id = static_cast<std::uint8_t>(to_int(v, 0, 255, k));
      else if (k == "position") m.position = to_float16(v, "actuator-status " + k, true);
      else if (k == "force") m.force = to_float16(v, "actuator-status " + k, true);
      else if (k == "speed") m.speed = to_float16(v, "actuator-status " + k, true);
      else m.power_rating_pct = static_cast<std::uint8_t>(to_int(v, 0, 127, k));
    }
    n = dc::encode(m, buf.data(), buf.size());
    *out_type = &dc::kActuatorStatus;
  } else {
    throw std::invalid_argument("unknown TYPE '" + type +
                                "' (esc-raw, actuator-array, node-status, esc-status, actuator-status)");
  }
  if (n == 0 && !(type == "esc-raw" && values.empty()) && !(type == "actuator-array" && values.empty()))
    throw std::invalid_argument(type + ": values do not encode");
  buf.resize(n);
  return buf;
}

std::vector<std::string> counter_changes(const dc::RxCounters& a, const dc::RxCounters& b) {
  std::vector<std::string> out;
  if (b.crc_errors != a.crc_errors) out.emplace_back("crc_error");
  if (b.toggle_errors != a.toggle_errors) out.emplace_back("toggle_error");
  if (b.malformed != a.malformed) out.emplace_back("malformed_frame");
  if (b.missed_start != a.missed_start) out.emplace_back("missed_start");
  if (b.interrupted != a.interrupted) out.emplace_back("interrupted_transfer");
  if (b.timeouts != a.timeouts) out.emplace_back("transfer_timeout");
  if (b.duplicates != a.duplicates) out.emplace_back("duplicate_transfer_id");
  if (b.tid_gaps != a.tid_gaps) out.emplace_back("transfer_id_gap");
  if (b.unknown_type != a.unknown_type) out.emplace_back("unknown_type");
  if (b.no_session != a.no_session) out.emplace_back("no_session");
  return out;
}

std::string format_counters(const dc::RxCounters& c) {
  std::ostringstream o;
  o << "frames=" << c.frames << " transfers=" << c.transfers << " crc_errors=" << c.crc_errors
    << " toggle_errors=" << c.toggle_errors << " malformed=" << c.malformed << " missed_start=" << c.missed_start
    << " interrupted=" << c.interrupted << " timeouts=" << c.timeouts << " duplicates=" << c.duplicates
    << " tid_gaps=" << c.tid_gaps << " unknown_type=" << c.unknown_type << " ignored=" << c.ignored
    << " no_session=" << c.no_session;
  return o.str();
}

}  // namespace omav::can_tool
