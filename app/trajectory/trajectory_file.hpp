#pragma once
// Trajectory files (docs/trajectory-format.md): CSV with a header row naming the columns,
// in any order, with the names log.csv uses:
//   required  t_s, x_m, y_m, z_m, qw, qx, qy, qz     (world position; Hamilton q, body → world)
//   optional  vx_m_s, vy_m_s, vz_m_s                (world velocity, all three or none)
//             wx_rad_s, wy_rad_s, wz_rad_s          (body rate, all three or none)
//             ax_m_s2, ay_m_s2, az_m_s2             (world acceleration, all three or none)
// A line whose first non-blank character is `#` is a comment; blank lines are skipped.
// Checked here (each error is a TrajectoryFileError "FILE:LINE: reason"): the header (unknown,
// duplicate, missing or incomplete columns), the field count of each row, numbers (a whole
// field, finite), time (starts at 0 within kTimeTolerance_s, increases strictly, spacing at
// most kMaxSpacing_s), unit quaternions (within SampledTrajectory::kQuatNormTolerance,
// normalised; q and −q in consecutive rows are both fine), the rotation between rows (at
// most SampledTrajectory::kMaxRotationStep_rad), and the number of rows (at least
// SampledTrajectory::kMinPoints, at most SampledTrajectory::kCapacity).
// Start-up only (allocates, throws).
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/reference/sampled_trajectory.hpp"

namespace omav::trajectory {

inline constexpr double kMaxSpacing_s = 0.1;
inline constexpr double kTimeTolerance_s = 1e-9;   // on "starts at 0" and on the spacing
inline constexpr std::size_t kMaxFileBytes = 64u << 20;  // 8192 rows need < 2 MB

/// "FILE:LINE: reason" (LINE 0: the file as a whole, "FILE: reason").
class TrajectoryFileError : public std::runtime_error {
 public:
  TrajectoryFileError(const std::string& file, int line, const std::string& reason)
      : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + reason),
        file_(file), line_(line) {}
  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }

 private:
  std::string file_;
  int line_;
};

/// The rows of a file, checked as above.
struct TrajectoryTable {
  std::string file;
  std::vector<TrajectorySample> samples;  // quaternions normalised
  std::vector<int> lines;                 // file line of each sample
  SampleColumns columns;
};

/// The column names, in the order the exporter writes them.
const std::vector<std::string>& required_columns();
const std::vector<std::string>& all_columns();

/// Reads and checks a file (name used in errors: the path as given).
TrajectoryTable read_trajectory_file(const std::string& path);
/// The same checks on a text, named `file` in errors.
TrajectoryTable parse_trajectory_text(const std::string& text, const std::string& file);

/// Builds `out` from the table (the table's checks include all of assign()'s: a refusal here
/// is reported like the others, naming the row's line).
void assign_table(const TrajectoryTable& t, SampledTrajectory& out);

}  // namespace omav::trajectory
