#pragma once
// The actuator envelope as linear constraints on the NMPC's wrench state and wrench rate
// (issue 16 item 1; derivation in docs/envelope.md). Through the allocation's pseudo-inverse
// (eq. 7) the force of tilt unit i, in its tilt plane (f_l, f_v), is x_i = M_i w with
// M_i = P_i A⁺ (2 × 6, P_i selects unit i's columns of X). With the linearisation point w̄
// of the real-time iteration (x̄_i = M_i w̄, T̄_i = |x̄_i|, e_i = x̄_i / T̄_i, n_i ⟂ e_i):
//   thrust   T_idle,i ≤ e_iᵀ M_i w ≤ (1 − thrust_margin) T_max,i        (tangent half-planes)
//   tilt     |n_iᵀ M_i ẇ| ≤ (1 − tilt_rate_margin) α̇_max T̄_i           (eq. 8 linearised)
// the first on the wrench state x_k (k ≥ 1), the second on the input u_k = ẇ_k (k < N);
// they are re-linearised at every preparation, like the dynamics. Plain data, fixed size.
#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace omav {
struct PlatformGeometry;
}

namespace omav::nmpc {

inline constexpr int kMaxEnvelopeUnits = 8;                 // = omav::kMaxTiltUnits
inline constexpr int kEnvelopeRows = 2 * kMaxEnvelopeUnits;  // per stage: thrust, tilt rate

/// How the NMPC bounds the wrench (nmpc.wrench_constraints).
enum class WrenchConstraints : std::uint8_t {
  kBox = 0,       // eq. 14-15 only: body-frame boxes on w and ẇ
  kEnvelope = 1,  // the boxes and the per-unit thrust and tilt-rate rows above
};

struct EnvelopeOptions {
  double thrust_margin{0.03};     // fraction of T_max kept free (tangent-plane error, lead)
  double tilt_rate_margin{0.1};   // fraction of α̇_max kept free
  // Below this fraction of T_max a unit's tilt-rate row is dropped (its direction e_i is
  // ill-defined there and the row α̇_max T̄_i would pin the lateral rate to ~0).
  double tilt_row_min_thrust{0.05};
};

struct WrenchEnvelope {
  int n_units{0};
  std::array<Eigen::Matrix<double, 2, 6>, kMaxEnvelopeUnits> M{};  // x_i = M_i w: rows f_l, f_v
  std::array<bool, kMaxEnvelopeUnits> tilt_locked{};  // M_i row f_l is zero, no tilt-rate row
  std::array<double, kMaxEnvelopeUnits> thrust_idle_N{}, thrust_max_N{};
  double tilt_rate_max_rad_s{0.0};
  EnvelopeOptions options;
  WrenchEnvelope() noexcept {
    for (auto& m : M) m.setZero();
  }
  bool valid() const noexcept { return n_units > 0 && n_units <= kMaxEnvelopeUnits; }
};

/// Start-up: the envelope of a platform (A⁺ by SVD, the rotor speed limits → unit thrust
/// limits, the servo slew limit). Throws std::invalid_argument if rank(A) < 6.
WrenchEnvelope make_wrench_envelope(const PlatformGeometry& g, const EnvelopeOptions& opt);

/// One stage's rows (the QP's general rows, in deviations from the linearisation point):
/// dx·Δw (thrust rows 0..n−1) and du·Δu (tilt rows n..2n−1) within [lb, ub]. w̄ = wrench of
/// x_k, ū = u_k. has_x: rows on the state (k ≥ 1), has_u: rows on the input (k < N).
/// Unused rows get infinite bounds. Real-time safe (noexcept, no allocation).
void envelope_rows(const WrenchEnvelope& env, const Eigen::Matrix<double, 6, 1>& w_bar,
                   const Eigen::Matrix<double, 6, 1>& u_bar, bool has_x, bool has_u,
                   Eigen::Matrix<double, kEnvelopeRows, 6>& dx,
                   Eigen::Matrix<double, kEnvelopeRows, 6>& du,
                   Eigen::Matrix<double, kEnvelopeRows, 1>& lb,
                   Eigen::Matrix<double, kEnvelopeRows, 1>& ub) noexcept;

}  // namespace omav::nmpc
