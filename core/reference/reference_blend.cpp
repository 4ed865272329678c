#include "core/reference/reference_blend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/reference/jet_rotation.hpp"

namespace omav {

namespace {

/// ω_B jets (value, ω̇, ω̈ as derivatives) of q_b ⊗ exp(ψ/2) for ψ's Taylor coefficients c[k]
/// and the base rate jet (ω_b, ω̇_b, ω̈_b as derivative values).
struct RateJet {
  Vec3 w, wdot, wddot;
};

RateJet blended_rate(const Jet3 (&psi)[3], const Vec3& wb, const Vec3& wb_dot,
                     const Vec3& wb_ddot, JetQuat* E_out) noexcept {
  const JetQuat E = jet_exp(psi);
  const JetQuat Ec = jet_conj(E);
  const JetQuat Ed{E.w.dt(), E.x.dt(), E.y.dt(), E.z.dt()};
  const JetQuat wE = jet_mul(Ec, Ed);  // ½ ω_E
  JetQuat W;                            // [0, ω_b] as a jet of order 2
  Jet3* Wc[3] = {&W.x, &W.y, &W.z};
  for (int i = 0; i < 3; ++i) {
    Wc[i]->c[0] = wb(i);
    Wc[i]->c[1] = wb_dot(i);
    Wc[i]->c[2] = 0.5 * wb_ddot(i);
  }
  const JetQuat Ad = jet_mul(jet_mul(Ec, W), E);  // [·, Rᵀ(E) ω_b]
  const Jet3 wx = Ad.x + wE.x * 2.0, wy = Ad.y + wE.y * 2.0, wz = Ad.z + wE.z * 2.0;
  if (E_out != nullptr) *E_out = E;
  return {Vec3(wx.derivative(0), wy.derivative(0), wz.derivative(0)),
          Vec3(wx.derivative(1), wy.derivative(1), wz.derivative(1)),
          Vec3(wx.derivative(2), wy.derivative(2), wz.derivative(2))};
}

void set_coeffs(Jet3 (&psi)[3], const Vec3 (&c)[4]) noexcept {
  for (int i = 0; i < 3; ++i)
    for (std::size_t k = 0; k < 4; ++k) psi[i].c[k] = c[k](static_cast<Eigen::Index>(i));
}

bool finite3(const Vec3& v) noexcept { return v.allFinite(); }

}  // namespace

void ReferenceBlend::init(const ReferencePoint& from, const ReferencePoint& b, double t_s,
                          double blend_s) noexcept {
  t_s_ = t_s;
  const Vec3 d[4] = {from.p_W_m - b.p_W_m, from.v_W_m_s - b.v_W_m_s,
                     from.a_W_m_s2 - b.a_W_m_s2, from.j_W_m_s3 - b.j_W_m_s3};
  dp_.init(d, blend_s);

  // ψ's Taylor coefficients at t_s, level by level (see the header).
  Vec3 c[4] = {quat_log(b.q_WB.conjugate() * from.q_WB), Vec3::Zero(), Vec3::Zero(),
               Vec3::Zero()};
  Jet3 psi[3];
  set_coeffs(psi, c);
  const RateJet r0 = blended_rate(psi, b.w_B_rad_s, b.wdot_B_rad_s2, b.wddot_B_rad_s3, nullptr);
  Mat3 Jr;
  for (int k = 0; k < 3; ++k) {
    Vec3 ck[4] = {c[0], Vec3::Unit(k), Vec3::Zero(), Vec3::Zero()};
    set_coeffs(psi, ck);
    Jr.col(k) = blended_rate(psi, b.w_B_rad_s, b.wdot_B_rad_s2, b.wddot_B_rad_s3, nullptr).w -
                r0.w;
  }
  const Mat3 Jr_inv = Jr.inverse();
  c[1] = Jr_inv * (from.w_B_rad_s - r0.w);
  set_coeffs(psi, c);
  const RateJet r1 = blended_rate(psi, b.w_B_rad_s, b.wdot_B_rad_s2, b.wddot_B_rad_s3, nullptr);
  c[2] = 0.5 * (Jr_inv * (from.wdot_B_rad_s2 - r1.wdot));
  set_coeffs(psi, c);
  const RateJet r2 = blended_rate(psi, b.w_B_rad_s, b.wdot_B_rad_s2, b.wddot_B_rad_s3, nullptr);
  c[3] = (Jr_inv * (from.wddot_B_rad_s3 - r2.wddot)) / 6.0;
  const Vec3 dpsi[4] = {c[0], c[1], 2.0 * c[2], 6.0 * c[3]};  // derivatives k! c_k
  psi_.init(dpsi, blend_s);
}

ReferencePoint ReferenceBlend::apply(const ReferencePoint& b, double t_s) const noexcept {
  const double tau = t_s - t_s_;
  ReferencePoint r = b;
  if (tau >= dp_.duration_s()) return r;
  Jet3 psi[3];
  for (int i = 0; i < 3; ++i) {
    const Jet3 dp = dp_.jet(i, tau);
    r.p_W_m(i) += dp.derivative(0);
    r.v_W_m_s(i) += dp.derivative(1);
    r.a_W_m_s2(i) += dp.derivative(2);
    r.j_W_m_s3(i) += dp.derivative(3);
    psi[i] = psi_.jet(i, tau);
  }
  JetQuat E;
  const RateJet w = blended_rate(psi, b.w_B_rad_s, b.wdot_B_rad_s2, b.wddot_B_rad_s3, &E);
  r.q_WB = (b.q_WB * jet_value(E)).normalized();
  r.w_B_rad_s = w.w;
  r.wdot_B_rad_s2 = w.wdot;
  r.wddot_B_rad_s3 = w.wddot;
  return r;
}

ReferencePoint ReferenceBlend::evaluate(const Reference& base, double t_s) const noexcept {
  const double t = t_s < t_s_ ? t_s_ : t_s;
  return apply(base.evaluate(t), t);
}

double ReferenceBlend::correction_angle_rad(double t_s) const noexcept {
  const double tau = t_s - t_s_;
  return Vec3(psi_.jet(0, tau).c[0], psi_.jet(1, tau).c[0], psi_.jet(2, tau).c[0]).norm();
}

const char* plan_status_name(PlanStatus s) noexcept {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kInfeasible: return "infeasible";
    case PlanStatus::kBadInput: return "bad input";
  }
  return "?";
}

bool plan_params_valid(const ReferencePlanParams& pp) noexcept {
  return std::isfinite(pp.margin) && pp.margin > 0.0 && pp.margin <= 1.0 &&
         std::isfinite(pp.rate_margin) && pp.rate_margin > 0.0 && pp.rate_margin <= 1.0 &&
         std::isfinite(pp.min_duration_s) && std::isfinite(pp.max_duration_s) &&
         pp.min_duration_s > 0.0 && pp.max_duration_s >= pp.min_duration_s &&
         pp.max_duration_s <= std::ldexp(pp.min_duration_s, kPlanMaxDoublings);
}

bool reference_point_valid(const ReferencePoint& r) noexcept {
  return finite3(r.p_W_m) && finite3(r.v_W_m_s) && finite3(r.a_W_m_s2) &&
         finite3(r.j_W_m_s3) && r.q_WB.coeffs().allFinite() &&
         std::fabs(r.q_WB.norm() - 1.0) <= 1e-6 && finite3(r.w_B_rad_s) &&
         finite3(r.wdot_B_rad_s2) && finite3(r.wddot_B_rad_s3);
}

namespace {

/// Worst bound use of base + blend over the blend's own samples; the correction angle
/// beyond kMaxCorrectionAngle_rad counts as outside.
BoundUse scan_candidate(const Reference& base, const ReferenceBlend& blend, double t0,
                        double t1, const RigidBodyParams& P, const WrenchBounds& b,
                        int& evaluations) noexcept {
  BoundUse worst;
  for (int k = 0; k <= kPlanSamples; ++k) {
    const double t = t0 + (t1 - t0) * static_cast<double>(k) / kPlanSamples;
    const ReferencePoint r = blend.evaluate(base, t);
    ++evaluations;
    worst = worse(worst, bound_use(wrench_demand(P, r), b, t));
    const double angle = blend.correction_angle_rad(t);
    if (!(angle <= kMaxCorrectionAngle_rad)) {
      BoundUse u;
      u.kind = BoundKind::kCorrectionAngle;
      u.t_s = t;
      u.value = angle;
      u.limit = kMaxCorrectionAngle_rad;
      u.ratio = std::numeric_limits<double>::infinity();
      worst = worse(worst, u);
    }
  }
  return worst;
}

// A plan need not be gentler than the reference in use: a component that the sample it starts
// from already needs near or beyond margin × its bound may go to kStartHeadroom × what that
// sample needs (never beyond the bound itself): the blend starts with the sample's own rates, so
// its first instants need about as much whatever its length. Without this a switch away from a
// reference that uses the margin (a trajectory file is checked against the full bounds) would be
// refused at any length.
constexpr double kStartHeadroom = 1.2;

void widen_to_start(WrenchBounds& lim, const WrenchDemand& d, const WrenchBounds& b) noexcept {
  WrenchDemand d0 = d;
  d0.f_B_N *= kStartHeadroom;
  d0.tau_B_Nm *= kStartHeadroom;
  d0.fdot_B_N_s *= kStartHeadroom;
  d0.taudot_B_Nm_s *= kStartHeadroom;
  for (int i = 0; i < 3; ++i) {
    lim.f_max_B_N(i) = std::max(lim.f_max_B_N(i), std::min(d0.f_B_N(i), b.f_max_B_N(i)));
    lim.f_min_B_N(i) = std::min(lim.f_min_B_N(i), std::max(d0.f_B_N(i), b.f_min_B_N(i)));
    lim.tau_max_B_Nm(i) = std::max(lim.tau_max_B_Nm(i), std::min(std::abs(d0.tau_B_Nm(i)), b.tau_max_B_Nm(i)));
    lim.fdot_max_B_N_s(i) =
        std::max(lim.fdot_max_B_N_s(i), std::min(std::abs(d0.fdot_B_N_s(i)), b.fdot_max_B_N_s(i)));
    lim.taudot_max_B_Nm_s(i) =
        std::max(lim.taudot_max_B_Nm_s(i), std::min(std::abs(d0.taudot_B_Nm_s(i)), b.taudot_max_B_Nm_s(i)));
  }
}

}  // namespace

ReferencePlan plan_blend(const Reference& base, const ReferencePoint& from, double t_s,
                         const RigidBodyParams& P, const WrenchBounds& bounds,
                         const ReferencePlanParams& pp, ReferenceBlend& out,
                         double extra_check_until_s) noexcept {
  ReferencePlan plan;
  if (!plan_params_valid(pp) || !reference_point_valid(from) || !std::isfinite(t_s) ||
      !std::isfinite(extra_check_until_s))
    return plan;  // kBadInput
  const ReferencePoint b0 = base.evaluate(t_s);
  if (!reference_point_valid(b0)) return plan;
  WrenchBounds lim = bounds.scaled(pp.margin);
  lim.fdot_max_B_N_s = pp.rate_margin * bounds.fdot_max_B_N_s;
  lim.taudot_max_B_Nm_s = pp.rate_margin * bounds.taudot_max_B_Nm_s;
  widen_to_start(lim, wrench_demand(P, from), bounds);

  ReferenceBlend cand;
  auto check = [&](double T, BoundUse& worst) noexcept {
    cand.init(from, b0, t_s, T);
    worst = scan_candidate(base, cand, t_s, t_s + T, P, lim, plan.evaluations);
    return worst.ratio <= 1.0;
  };

  // Doubling from T_min (the last step clamped to T_max) to the first feasible duration.
  // Not T_max first: with a moving start a long blend can be worse than a short one (the
  // start rate integrates into a large excursion).
  double lo = 0.0, hi = 0.0;
  BoundUse w, w_hi, w_best;
  w_best.ratio = std::numeric_limits<double>::infinity();
  for (double T = pp.min_duration_s;; T = std::min(2.0 * T, pp.max_duration_s)) {
    if (check(T, w)) {
      hi = T;
      w_hi = w;
      break;
    }
    if (!(w.ratio >= w_best.ratio)) w_best = w;
    lo = T;
    if (T >= pp.max_duration_s) {
      plan.status = PlanStatus::kInfeasible;
      plan.duration_s = pp.max_duration_s;
      plan.worst = w_best;
      return plan;
    }
  }
  if (lo > 0.0) {
    for (int k = 0; k < kPlanBisections; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (check(mid, w)) {
        hi = mid;
        w_hi = w;
      } else {
        lo = mid;
      }
    }
  }
  cand.init(from, b0, t_s, hi);
  plan.duration_s = hi;
  plan.worst = w_hi;
  if (extra_check_until_s > t_s + hi) {
    // The blend's window was checked above; the base alone from its end on (a climb that goes
    // on after the blend). Rescanning the window at another spacing could only find the same
    // demand between other samples (a 1e-4 excess at the limit), not a different plan.
    const BoundUse w_extra = scan_candidate(base, cand, t_s + hi, extra_check_until_s, P, lim,
                                            plan.evaluations);
    plan.worst = worse(plan.worst, w_extra);
    if (!(w_extra.ratio <= 1.0)) {
      plan.status = PlanStatus::kInfeasible;
      return plan;
    }
  }
  plan.status = PlanStatus::kOk;
  out = cand;
  return plan;
}

}  // namespace omav
