#include "app/ops/mission_file.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "app/ops/command_text.hpp"

namespace omav::ops {

namespace fs = std::filesystem;

MissionError::MissionError(const std::string& file, int line, const std::string& reason)
    : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + reason),
      file_(file), line_(line), reason_(reason) {}

namespace {

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

}  // namespace

std::vector<MissionCommand> parse_mission(const std::string& text, const std::string& path) {
  std::vector<MissionCommand> out;
  out.reserve(16);
  const fs::path folder = fs::path(path).parent_path();
  std::istringstream in(text);
  std::string raw;
  int line_no = 0, prev_line = 0;
  double prev_t = 0.0;
  std::string prev_word;  // prev_t as typed (a message with 6 digits could say "1 s is before 1 s")
  while (std::getline(in, raw)) {
    ++line_no;
    // A UTF-8 byte order mark (editors on Windows write one) is not part of the first time.
    if (line_no == 1 && raw.rfind("\xEF\xBB\xBF", 0) == 0) raw.erase(0, 3);
    if (raw.size() > kMaxMissionLineBytes)
      throw MissionError(path, line_no, "line is " + std::to_string(raw.size()) + " bytes long, at most " +
                                            std::to_string(kMaxMissionLineBytes));
    const auto hash = raw.find('#');
    const std::string line = trimmed(hash == std::string::npos ? raw : raw.substr(0, hash));
    if (line.empty()) continue;
    const auto sep = line.find_first_of(" \t");
    const std::string t_word = line.substr(0, sep);
    const std::string rest = sep == std::string::npos ? "" : trimmed(line.substr(sep));
    double t = 0.0;
    const auto r = std::from_chars(t_word.data(), t_word.data() + t_word.size(), t, std::chars_format::general);
    if (r.ec != std::errc() || r.ptr != t_word.data() + t_word.size())
      throw MissionError(path, line_no, "expected 'T_S COMMAND [ARGS]' with T_S a time in seconds, got '" +
                                            t_word + "'");
    if (!std::isfinite(t)) throw MissionError(path, line_no, "time '" + t_word + "' is not finite");
    if (t < 0.0) throw MissionError(path, line_no, "time " + t_word + " s is negative (expected >= 0)");
    if (prev_line > 0 && t < prev_t)
      throw MissionError(path, line_no, "time " + t_word + " s is before " + prev_word + " s of line " +
                                            std::to_string(prev_line) + " (times must be non-decreasing)");
    if (rest.empty()) throw MissionError(path, line_no, "no command after the time " + t_word + " s");
    ParsedCommand p = parse_command(rest);
    if (!p.ok()) throw MissionError(path, line_no, p.message);
    if (p.command.verb == flight::OperatorVerb::kStatus)
      throw MissionError(path, line_no, "status is not a mission command (it changes nothing)");
    if (p.command.verb == flight::OperatorVerb::kTrack) {
      fs::path f(p.command.track_file);
      if (f.is_relative()) f = folder / f;
      const std::string resolved = f.lexically_normal().string();
      if (resolved.size() > kMaxTrackFileBytes)
        throw MissionError(path, line_no, "track: the resolved path " + resolved + " is " +
                                              std::to_string(resolved.size()) + " bytes long, at most " +
                                              std::to_string(kMaxTrackFileBytes) + " fit");
      std::error_code ec;
      if (!fs::is_regular_file(resolved, ec))
        throw MissionError(path, line_no, "track: " + std::string(p.command.track_file) +
                                              ": no such file (resolved to " + resolved +
                                              ", relative to the mission file's folder)");
      std::memcpy(p.command.track_file, resolved.c_str(), resolved.size() + 1);
    }
    if (out.size() >= kMaxMissionCommands)
      throw MissionError(path, line_no, "more than " + std::to_string(kMaxMissionCommands) + " commands");
    p.command.id = static_cast<std::uint32_t>(line_no);
    out.push_back(MissionCommand{t, p.command, line_no});
    prev_t = t;
    prev_word = t_word;
    prev_line = line_no;
  }
  if (out.empty()) throw MissionError(path, 0, "no command (a mission has at least one 'T_S COMMAND' line)");
  out.shrink_to_fit();
  return out;
}

std::vector<MissionCommand> load_mission(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw MissionError(path, 0, "cannot read: no such regular file");
  const auto size = fs::file_size(path, ec);
  if (ec) throw MissionError(path, 0, "cannot read: " + ec.message());
  if (size > kMaxMissionFileBytes)
    throw MissionError(path, 0, "file is " + std::to_string(size) + " bytes, at most " +
                                    std::to_string(kMaxMissionFileBytes));
  std::ifstream f(path, std::ios::binary);
  if (!f) throw MissionError(path, 0, "cannot open for reading");
  std::ostringstream s;
  s << f.rdbuf();
  return parse_mission(s.str(), path);
}

}  // namespace omav::ops
