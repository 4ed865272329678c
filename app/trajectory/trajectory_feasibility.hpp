#pragma once
// Dynamic feasibility of a trajectory against the NMPC's bounds (core/nmpc/nmpc_params.hpp as
// configured, paper eq. 14-15), for the controller's rigid-body model (eq. 4, vehicle: section)
// without disturbance:
//   f_B = R(q)ᵀ m (a − g_W)                 τ_B = J ω̇ + ω × J ω          (nmpc::wrench_feedforward)
//   ḟ_B = m R(q)ᵀ j − ω × f_B               τ̇_B = J ω̈ + ω̇ × J ω + ω × J ω̇
// (d/dt R(q)ᵀ x = R(q)ᵀ ẋ − ω × R(q)ᵀ x). Checked at every point and at kSubSamples − 1 times
// inside each interval, per axis: f_min ≤ f ≤ f_max, |τ| ≤ τ_max, |ḟ| ≤ ḟ_max, |τ̇| ≤ τ̇_max.
// A trajectory that needs exactly its bound is feasible; one that needs more leaves the NMPC
// no margin for disturbances or errors and is refused before arming.
// Start-up only.
#include <string>
#include <vector>

#include "app/trajectory/trajectory_file.hpp"
#include "core/nmpc/nmpc_model.hpp"
#include "core/nmpc/nmpc_params.hpp"

namespace omav::trajectory {

inline constexpr int kSubSamples = 4;  // checks per interval (at the point and 3 inside)

struct WrenchAndRate {
  Vec6 wrench{Vec6::Zero()};  // [f_B; τ_B]
  Vec6 rate{Vec6::Zero()};    // [ḟ_B; τ̇_B]
};
/// The wrench and wrench rate that make the model follow r exactly (header formulas).
WrenchAndRate required_wrench(const nmpc::ModelParams& m, const ReferencePoint& r) noexcept;

/// The worst excess of one component over the whole trajectory.
struct Violation {
  int component{0};       // 0-2 f_B, 3-5 τ_B, 6-8 ḟ_B, 9-11 τ̇_B (x, y, z)
  std::size_t row{0};     // the interval's first row (index into the samples)
  double t_s{0.0};
  double value{0.0};      // what the trajectory needs
  double bound{0.0};      // the bound it passes (signed: the lower bound for a too-negative force)
  double excess{0.0};     // |value| beyond the bound (> 0)
};

/// One entry per violated component (empty: feasible).
std::vector<Violation> find_violations(const SampledTrajectory& t, const RigidBodyParams& body,
                                       const nmpc::NmpcParams& bounds);

/// Throws TrajectoryFileError naming the line and time of the first violated component's
/// worst point and listing every violated component (line, time, value, bound, excess).
void check_feasible(const TrajectoryTable& table, const SampledTrajectory& t, const RigidBodyParams& body,
                    const nmpc::NmpcParams& bounds);

}  // namespace omav::trajectory
