#pragma once
// Mission files (issue 12 item 5; docs/operator-protocol.md): timed operator commands that
// omav_sim --mission plays through the mode machine, one per line:
//   T_S COMMAND [ARGS]      e.g.  0 arm / 1 takeoff 1.0 / 5 track fig8.csv / 40 land
// with the words of app/ops/command_text.hpp (`status` excepted: it changes nothing). `#`
// starts a comment (whole line or after the command); blank lines are skipped; CRLF line ends
// and a UTF-8 byte order mark at the start are accepted. Times are
// seconds since the start of the run, finite, >= 0 and non-decreasing (equal times run in
// file order). `track FILE`: a relative FILE is relative to the mission file's folder; the
// command carries the resolved path, which must name an existing regular file.
// Capacity: at most kMaxMissionCommands commands, lines of at most kMaxMissionLineBytes,
// files of at most kMaxMissionFileBytes; the list is allocated once when the file is loaded
// (start-up), never while flying.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/flight/operator_command.hpp"

namespace omav::ops {

inline constexpr std::size_t kMaxMissionCommands = 1024;
inline constexpr std::size_t kMaxMissionLineBytes = 512;
inline constexpr std::size_t kMaxMissionFileBytes = 1 << 20;

struct MissionCommand {
  double t_s{0.0};                  // when to issue it, s since the start of the run
  flight::OperatorCommand command;  // id = its line number in the file
  int line{0};                      // 1-based line in the mission file (for messages)
};

/// "FILE:LINE: REASON" (LINE 0: the file as a whole, "FILE: REASON").
class MissionError : public std::runtime_error {
 public:
  MissionError(const std::string& file, int line, const std::string& reason);
  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string reason_;
};

/// Plays a loaded mission against the run's clock: each command once, in file order, as soon
/// as the clock reaches its time. noexcept, no heap (the simulation loop may call it every step).
class MissionCursor {
 public:
  explicit MissionCursor(const std::vector<MissionCommand>& mission) noexcept : m_(&mission) {}
  /// The next command whose time is <= t_s (and advance past it), or nullptr. Call in a loop
  /// to get every command due at t_s.
  const MissionCommand* next_due(double t_s) noexcept {
    if (i_ >= m_->size() || (*m_)[i_].t_s > t_s) return nullptr;
    return &(*m_)[i_++];
  }
  bool done() const noexcept { return i_ >= m_->size(); }
  std::size_t issued() const noexcept { return i_; }

 private:
  const std::vector<MissionCommand>* m_;
  std::size_t i_{0};
};

/// Load and check a mission file; throws MissionError naming the file, the line and why.
std::vector<MissionCommand> load_mission(const std::string& path);
/// The same checks on a text; `path` names it in messages and gives the folder `track`
/// files are relative to.
std::vector<MissionCommand> parse_mission(const std::string& text, const std::string& path);

}  // namespace omav::ops
