#include "app/trajectory/trajectory_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace omav::trajectory {

namespace {

// Where a column's value goes.
enum class Field { kT, kPx, kPy, kPz, kQw, kQx, kQy, kQz, kVx, kVy, kVz, kWx, kWy, kWz, kAx, kAy, kAz };
constexpr int kFields = 17;

struct Column {
  const char* name;
  Field field;
};
constexpr Column kColumns[kFields] = {
    {"t_s", Field::kT},        {"x_m", Field::kPx},       {"y_m", Field::kPy},       {"z_m", Field::kPz},
    {"qw", Field::kQw},        {"qx", Field::kQx},        {"qy", Field::kQy},        {"qz", Field::kQz},
    {"vx_m_s", Field::kVx},    {"vy_m_s", Field::kVy},    {"vz_m_s", Field::kVz},    {"wx_rad_s", Field::kWx},
    {"wy_rad_s", Field::kWy},  {"wz_rad_s", Field::kWz},  {"ax_m_s2", Field::kAx},   {"ay_m_s2", Field::kAy},
    {"az_m_s2", Field::kAz}};
constexpr int kRequired = 8;  // the first 8 of kColumns

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(trim(cur));
  return out;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string list(int from, int to) {
  std::string s;
  for (int i = from; i < to; ++i) s += std::string(i > from ? "," : "") + kColumns[i].name;
  return s;
}

bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

void set(TrajectorySample& x, Field f, double v) {
  switch (f) {
    case Field::kT: x.t_s = v; break;
    case Field::kPx: x.p_W_m.x() = v; break;
    case Field::kPy: x.p_W_m.y() = v; break;
    case Field::kPz: x.p_W_m.z() = v; break;
    case Field::kQw: x.q_WB.w() = v; break;
    case Field::kQx: x.q_WB.x() = v; break;
    case Field::kQy: x.q_WB.y() = v; break;
    case Field::kQz: x.q_WB.z() = v; break;
    case Field::kVx: x.v_W_m_s.x() = v; break;
    case Field::kVy: x.v_W_m_s.y() = v; break;
    case Field::kVz: x.v_W_m_s.z() = v; break;
    case Field::kWx: x.w_B_rad_s.x() = v; break;
    case Field::kWy: x.w_B_rad_s.y() = v; break;
    case Field::kWz: x.w_B_rad_s.z() = v; break;
    case Field::kAx: x.a_W_m_s2.x() = v; break;
    case Field::kAy: x.a_W_m_s2.y() = v; break;
    case Field::kAz: x.a_W_m_s2.z() = v; break;
  }
}

// Header → the kColumns index of each file column; checks unknown, duplicate, missing and
// incomplete groups.
std::vector<int> parse_header(const std::string& file, int line, const std::string& text, SampleColumns& cols) {
  const std::vector<std::string> names = split(text);
  double dummy = 0.0;
  if (parse_number(names[0], dummy))
    throw TrajectoryFileError(file, line, "expected a header row naming the columns (" + list(0, kRequired) +
                                              ", optional ones after them), found a number: '" + names[0] + "'");
  std::vector<int> index;
  int seen_at[kFields];
  for (int& s : seen_at) s = -1;
  for (std::size_t c = 0; c < names.size(); ++c) {
    int found = -1;
    for (int k = 0; k < kFields; ++k)
      if (names[c] == kColumns[k].name) found = k;
    if (found < 0)
      throw TrajectoryFileError(file, line, "unknown column '" + names[c] + "' (column " + std::to_string(c + 1) +
                                                "); known columns: " + list(0, kFields));
    if (seen_at[found] >= 0)
      throw TrajectoryFileError(file, line, "duplicate column '" + names[c] + "' (columns " +
                                                std::to_string(seen_at[found] + 1) + " and " + std::to_string(c + 1) + ")");
    seen_at[found] = static_cast<int>(c);
    index.push_back(found);
  }
  for (int k = 0; k < kRequired; ++k)
    if (seen_at[k] < 0)
      throw TrajectoryFileError(file, line, std::string("missing required column '") + kColumns[k].name +
                                                "' (required: " + list(0, kRequired) + ")");
  bool* flags[3] = {&cols.velocity, &cols.body_rate, &cols.acceleration};
  for (int g = 0; g < 3; ++g) {
    const int b = kRequired + 3 * g;
    const int n = (seen_at[b] >= 0) + (seen_at[b + 1] >= 0) + (seen_at[b + 2] >= 0);
    if (n != 0 && n != 3) {
      std::string missing;
      for (int k = b; k < b + 3; ++k)
        if (seen_at[k] < 0) missing += std::string(missing.empty() ? "" : ", ") + "'" + kColumns[k].name + "'";
      throw TrajectoryFileError(file, line, "incomplete column group: missing " + missing + " (" + list(b, b + 3) +
                                                " come all three or none)");
    }
    *flags[g] = n == 3;
  }
  return index;
}

double rad_to_deg(double r) { return r * 57.29577951308232; }

}  // namespace

const std::vector<std::string>& required_columns() {
  static const std::vector<std::string> v = [] {
    std::vector<std::string> r;
    for (int k = 0; k < kRequired; ++k) r.emplace_back(kColumns[k].name);
    return r;
  }();
  return v;
}

const std::vector<std::string>& all_columns() {
  static const std::vector<std::string> v = [] {
    std::vector<std::string> r;
    for (const Column& c : kColumns) r.emplace_back(c.name);
    return r;
  }();
  return v;
}

TrajectoryTable parse_trajectory_text(const std::string& text, const std::string& file) {
  TrajectoryTable t;
  t.file = file;
  if (text.compare(0, 2, "\xFF\xFE") == 0 || text.compare(0, 2, "\xFE\xFF") == 0)
    throw TrajectoryFileError(file, 1, "the file is UTF-16 text (it starts with a UTF-16 byte order mark), "
                                       "expected ASCII or UTF-8 text");
  // A UTF-8 byte order mark (spreadsheet exports) is not part of the first column's name.
  const bool bom = text.compare(0, 3, "\xEF\xBB\xBF") == 0;
  std::istringstream in(bom ? text.substr(3) : text);
  std::string raw;
  int line = 0;
  std::vector<int> index;  // empty until the header is read
  while (std::getline(in, raw)) {
    ++line;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    if (raw.find('\r') != std::string::npos)
      throw TrajectoryFileError(file, line, "a carriage return (CR) inside the line, expected LF or CRLF line ends "
                                            "(CR-only line ends are not accepted)");
    const std::string s = trim(raw);
    if (s.empty() || s[0] == '#') continue;
    if (index.empty()) {
      index = parse_header(file, line, s, t.columns);
      continue;
    }
    const std::vector<std::string> fields = split(s);
    if (fields.size() != index.size())
      throw TrajectoryFileError(file, line, std::to_string(fields.size()) + " fields, expected " +
                                                std::to_string(index.size()) + " (one per header column)");
    if (t.samples.size() == SampledTrajectory::kCapacity)
      throw TrajectoryFileError(file, line, "more than " + std::to_string(SampledTrajectory::kCapacity) +
                                                " data rows (the fixed capacity; " +
                                                fmt("%.2f", static_cast<double>(SampledTrajectory::kCapacity - 1) * 0.01) +
                                                " s at 100 Hz)");
    TrajectorySample x;
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const Column& col = kColumns[index[c]];
      double v = 0.0;
      if (!parse_number(fields[c], v))
        throw TrajectoryFileError(file, line, std::string("column '") + col.name + "': '" + fields[c] + "' is not a number");
      if (!std::isfinite(v))
        throw TrajectoryFileError(file, line, std::string("column '") + col.name + "': '" + fields[c] +
                                                  "' is not finite (expected a finite number)");
      set(x, col.field, v);
    }
    // Time.
    if (t.samples.empty()) {
      if (std::abs(x.t_s) > kTimeTolerance_s)
        throw TrajectoryFileError(file, line, "the first time is " + fmt("%.9g", x.t_s) + " s, expected 0 (time starts at 0)");
    } else {
      const double prev = t.samples.back().t_s;
      const std::string where = " (line " + std::to_string(t.lines.back()) + ")";
      if (x.t_s == prev)
        throw TrajectoryFileError(file, line, "repeated time " + fmt("%.9g", x.t_s) + " s, as the previous row" + where +
                                                  ": times must increase strictly");
      if (x.t_s < prev)
        throw TrajectoryFileError(file, line, "time " + fmt("%.9g", x.t_s) + " s is before the previous row's " +
                                                  fmt("%.9g", prev) + " s" + where + ": times must increase strictly");
      if (x.t_s - prev > kMaxSpacing_s + kTimeTolerance_s)
        throw TrajectoryFileError(file, line, "spacing " + fmt("%.9g", x.t_s - prev) + " s after the previous row" + where +
                                                  ", expected at most " + fmt("%g", kMaxSpacing_s) + " s");
    }
    // Quaternion.
    const double norm = x.q_WB.norm();
    if (std::abs(norm - 1.0) > SampledTrajectory::kQuatNormTolerance)
      throw TrajectoryFileError(file, line, "quaternion (qw, qx, qy, qz) has norm " + fmt("%.9g", norm) +
                                                ", expected 1 within " + fmt("%g", SampledTrajectory::kQuatNormTolerance) +
                                                " (normalised within that tolerance)");
    x.q_WB.normalize();
    if (!t.samples.empty()) {
      const double step = quat_log(t.samples.back().q_WB.conjugate() * x.q_WB).norm();  // q and −q alike
      if (step > SampledTrajectory::kMaxRotationStep_rad)
        throw TrajectoryFileError(file, line, "rotation of " + fmt("%.3g", rad_to_deg(step)) +
                                                  " deg from the previous row (line " + std::to_string(t.lines.back()) +
                                                  "), expected at most " +
                                                  fmt("%.3g", rad_to_deg(SampledTrajectory::kMaxRotationStep_rad)) +
                                                  " deg between rows (sample the rotation more densely)");
    }
    t.samples.push_back(x);
    t.lines.push_back(line);
  }
  if (index.empty())
    throw TrajectoryFileError(file, line, "no header row (expected a row naming the columns: " + list(0, kRequired) +
                                              ", optional ones after them)");
  if (t.samples.size() < SampledTrajectory::kMinPoints)
    throw TrajectoryFileError(file, line, std::to_string(t.samples.size()) + " data rows, expected at least " +
                                              std::to_string(SampledTrajectory::kMinPoints) +
                                              " (the interpolation's derivative stencil)");
  return t;
}

TrajectoryTable read_trajectory_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TrajectoryFileError(path, 0, "cannot open the file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw TrajectoryFileError(path, 0, "cannot read the file");
  if (static_cast<std::size_t>(size) > kMaxFileBytes)
    throw TrajectoryFileError(path, 0, std::to_string(size) + " bytes, expected at most " + std::to_string(kMaxFileBytes));
  in.seekg(0);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw TrajectoryFileError(path, 0, "read error");
  return parse_trajectory_text(ss.str(), path);
}

void assign_table(const TrajectoryTable& t, SampledTrajectory& out) {
  const AssignResult r = out.assign(t.samples.data(), t.samples.size(), t.columns);
  if (r.ok()) return;
  const int line = r.index < t.lines.size() ? t.lines[r.index] : (t.lines.empty() ? 0 : t.lines.back());
  throw TrajectoryFileError(t.file, line, std::string("refused by the interpolation: ") + to_string(r.error));
}

}  // namespace omav::trajectory
