#pragma once
// Writes any Reference (e.g. a built-in scenario) as a trajectory file (trajectory_file.hpp):
// rows at t_k = k / rate_hz for k = 0 .. ⌊duration · rate⌋, plus a last row at the duration if
// it falls between the grid points; columns t_s, pose, and (unless pose_only) v, ω_B, a from
// the reference's own derivatives. Values with 15 significant digits. Start-up / tool code.
#include <string>

#include "core/reference/reference.hpp"

namespace omav::trajectory {

struct ExportOptions {
  double duration_s{0.0};
  double rate_hz{100.0};   // ≥ 1 / kMaxSpacing_s (10 Hz), ≤ 10 kHz
  bool pose_only{false};   // only the required columns
  std::string comment;     // written as a leading `# ` line (may be empty)
};

/// The file's text. Throws std::invalid_argument for a rate out of range, a duration that is
/// not finite and > 0, or more rows than SampledTrajectory::kCapacity.
std::string export_trajectory_text(const Reference& ref, const ExportOptions& o);
/// Writes it to `path`; throws std::runtime_error naming the path on an I/O failure.
void export_trajectory_file(const Reference& ref, const ExportOptions& o, const std::string& path);

}  // namespace omav::trajectory
