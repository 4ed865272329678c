#include "core/reference/sampled_trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "core/reference/so3_chart.hpp"
#include "core/reference/stencil_weights.hpp"

namespace omav {

const char* to_string(SampleError e) noexcept {
  switch (e) {
    case SampleError::kNone: return "ok";
    case SampleError::kTooFewPoints: return "too few points";
    case SampleError::kTooManyPoints: return "too many points";
    case SampleError::kNonFinite: return "non-finite value";
    case SampleError::kTimeNotIncreasing: return "time not increasing";
    case SampleError::kQuaternionNotUnit: return "quaternion not unit";
    case SampleError::kRotationStepTooLarge: return "rotation step too large";
  }
  return "?";
}

namespace {

// Value and derivatives of one knot (see the header: given columns, else the stencil).
struct Knot {
  Vec3 p, v, a, j;
  so3::ChartRates chart;  // φ̇, φ̈, φ⃛ in the knot's own chart (φ = 0)
  so3::BodyRates body;    // ω, ω̇, ω̈
};

Knot knot(const TrajectorySample* s, std::size_t n, std::size_t i, SampleColumns cols,
          const Quat& q_i) noexcept {
  constexpr std::size_t kN = kStencilMaxNodes;  // 5 = SampledTrajectory::kMinPoints
  std::size_t j0 = i < 2 ? 0 : i - 2;
  if (j0 + kN > n) j0 = n - kN;
  double x[kN];
  for (std::size_t m = 0; m < kN; ++m) x[m] = s[j0 + m].t_s - s[i].t_s;
  double w[kStencilMaxNodes][kStencilMaxOrder + 1];
  stencil_weights(0.0, x, kN, w);
  const auto d = [&](Vec3 TrajectorySample::*field, std::size_t order) {
    Vec3 r = Vec3::Zero();
    for (std::size_t m = 0; m < kN; ++m) r += w[m][order] * (s[j0 + m].*field);
    return r;
  };
  Knot k;
  k.p = s[i].p_W_m;
  k.v = cols.velocity ? s[i].v_W_m_s : d(&TrajectorySample::p_W_m, 1);
  if (cols.acceleration) {
    k.a = s[i].a_W_m_s2;
    k.j = d(&TrajectorySample::a_W_m_s2, 1);
  } else if (cols.velocity) {
    k.a = d(&TrajectorySample::v_W_m_s, 1);
    k.j = d(&TrajectorySample::v_W_m_s, 2);
  } else {
    k.a = d(&TrajectorySample::p_W_m, 2);
    k.j = d(&TrajectorySample::p_W_m, 3);
  }
  if (cols.body_rate) {
    k.body.w_B_rad_s = s[i].w_B_rad_s;
    k.body.wdot_B_rad_s2 = d(&TrajectorySample::w_B_rad_s, 1);
    k.body.wddot_B_rad_s3 = d(&TrajectorySample::w_B_rad_s, 2);
    k.chart = so3::chart_rates(Vec3::Zero(), k.body);
  } else {
    // ψ_j = Log(q_i⁻¹ q_j): the chart of q_i sampled at the stencil's points (ψ_i = 0).
    for (std::size_t m = 0; m < kN; ++m) {
      const Vec3 psi = quat_log(q_i.conjugate() * s[j0 + m].q_WB.normalized());
      k.chart.d1 += w[m][1] * psi;
      k.chart.d2 += w[m][2] * psi;
      k.chart.d3 += w[m][3] * psi;
    }
    k.body = so3::body_rates(Vec3::Zero(), k.chart);
  }
  return k;
}

// Septic Hermite on [0, h] (header comment), coefficients in τ = t − t_i (not normalised).
void septic(const double y0[4], const double y1[4], double h, double out[8]) noexcept {
  const double h2 = h * h, h3 = h2 * h;
  double c[8];
  c[0] = y0[0];
  c[1] = h * y0[1];
  c[2] = h2 * y0[2] / 2.0;
  c[3] = h3 * y0[3] / 6.0;
  const double r0 = y1[0] - (c[0] + c[1] + c[2] + c[3]);
  const double r1 = h * y1[1] - (c[1] + 2.0 * c[2] + 3.0 * c[3]);
  const double r2 = h2 * y1[2] - (2.0 * c[2] + 6.0 * c[3]);
  const double r3 = h3 * y1[3] - 6.0 * c[3];
  c[4] = 35.0 * r0 - 15.0 * r1 + 2.5 * r2 - r3 / 6.0;
  c[5] = -84.0 * r0 + 39.0 * r1 - 7.0 * r2 + 0.5 * r3;
  c[6] = 70.0 * r0 - 34.0 * r1 + 6.5 * r2 - 0.5 * r3;
  c[7] = -20.0 * r0 + 10.0 * r1 - 2.0 * r2 + r3 / 6.0;
  double hk = 1.0;
  for (int k = 0; k < 8; ++k) {
    out[k] = c[k] / hk;
    hk *= h;
  }
}

// Value and first three derivatives of Σ c_k τ^k.
void poly(const double c[8], double tau, double out[4]) noexcept {
  for (int m = 0; m <= 3; ++m) {
    double acc = 0.0;
    for (int k = 7; k >= m; --k) {
      double falling = 1.0;
      for (int i = 0; i < m; ++i) falling *= static_cast<double>(k - i);
      acc = acc * tau + c[k] * falling;
    }
    out[m] = acc;
  }
}

bool finite(const Vec3& v) noexcept { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

ReferencePoint hold(const Vec3& p, const Quat& q) noexcept {
  ReferencePoint r;
  r.p_W_m = p;
  r.q_WB = q;
  return r;
}
}  // namespace

AssignResult SampledTrajectory::assign(const TrajectorySample* s, std::size_t n, SampleColumns cols) noexcept {
  n_ = 0;
  if (n < kMinPoints) return {SampleError::kTooFewPoints, n};
  if (n > kCapacity) return {SampleError::kTooManyPoints, n};
  for (std::size_t i = 0; i < n; ++i) {
    const TrajectorySample& x = s[i];
    if (!std::isfinite(x.t_s) || !finite(x.p_W_m) || !std::isfinite(x.q_WB.w()) || !finite(x.q_WB.vec()) ||
        (cols.velocity && !finite(x.v_W_m_s)) || (cols.body_rate && !finite(x.w_B_rad_s)) ||
        (cols.acceleration && !finite(x.a_W_m_s2)))
      return {SampleError::kNonFinite, i};
    if (std::abs(x.q_WB.norm() - 1.0) > kQuatNormTolerance) return {SampleError::kQuaternionNotUnit, i};
    if (i == 0) continue;
    if (!(x.t_s > s[i - 1].t_s)) return {SampleError::kTimeNotIncreasing, i};
    const Vec3 step = quat_log(s[i - 1].q_WB.normalized().conjugate() * x.q_WB.normalized());
    if (step.norm() > kMaxRotationStep_rad) return {SampleError::kRotationStepTooLarge, i};
  }

  Quat base = s[0].q_WB.normalized();
  Knot k0 = knot(s, n, 0, cols, base);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    Quat next = s[i + 1].q_WB.normalized();
    if (base.dot(next) < 0.0) next.coeffs() = -next.coeffs();  // q and −q: keep q continuous
    const Knot k1 = knot(s, n, i + 1, cols, next);
    const double h = s[i + 1].t_s - s[i].t_s;
    Segment& g = seg_[i];
    const Vec3 phi_end = quat_log(base.conjugate() * next);  // scalar part ≥ 0: Exp gives `next`
    const so3::ChartRates e = so3::chart_rates(phi_end, k1.body);
    for (int a = 0; a < 3; ++a) {
      const double p0[4] = {k0.p(a), k0.v(a), k0.a(a), k0.j(a)};
      const double p1[4] = {k1.p(a), k1.v(a), k1.a(a), k1.j(a)};
      septic(p0, p1, h, g.p[a]);
      const double f0[4] = {0.0, k0.chart.d1(a), k0.chart.d2(a), k0.chart.d3(a)};
      const double f1[4] = {phi_end(a), e.d1(a), e.d2(a), e.d3(a)};
      septic(f0, f1, h, g.phi[a]);
    }
    g.q0[0] = base.w();
    g.q0[1] = base.x();
    g.q0[2] = base.y();
    g.q0[3] = base.z();
    t_[i] = s[i].t_s;
    base = next;
    k0 = k1;
  }
  t_[n - 1] = s[n - 1].t_s;
  first_ = hold(s[0].p_W_m, s[0].q_WB.normalized());
  last_ = hold(s[n - 1].p_W_m, base);
  n_ = n;
  return {};
}

ReferencePoint SampledTrajectory::evaluate_segment(std::size_t i, double tau) const noexcept {
  const Segment& g = seg_[i];
  ReferencePoint r;
  Vec3 phi;
  so3::ChartRates c;
  for (int a = 0; a < 3; ++a) {
    double v[4];
    poly(g.p[a], tau, v);
    r.p_W_m(a) = v[0];
    r.v_W_m_s(a) = v[1];
    r.a_W_m_s2(a) = v[2];
    r.j_W_m_s3(a) = v[3];
    poly(g.phi[a], tau, v);
    phi(a) = v[0];
    c.d1(a) = v[1];
    c.d2(a) = v[2];
    c.d3(a) = v[3];
  }
  const so3::BodyRates b = so3::body_rates(phi, c);
  r.q_WB = (Quat(g.q0[0], g.q0[1], g.q0[2], g.q0[3]) * so3::chart_exp(phi)).normalized();
  r.w_B_rad_s = b.w_B_rad_s;
  r.wdot_B_rad_s2 = b.wdot_B_rad_s2;
  r.wddot_B_rad_s3 = b.wddot_B_rad_s3;
  return r;
}

ReferencePoint SampledTrajectory::evaluate(double t_s) const noexcept {
  if (n_ < kMinPoints) return ReferencePoint{};
  if (!(t_s >= t_[0])) return first_;  // also NaN
  if (t_s > t_[n_ - 1]) return last_;
  // The segment i with t_i ≤ t (the last one for t = t_{n−1}).
  const double* end = t_.data() + n_;
  std::size_t i = static_cast<std::size_t>(std::upper_bound(t_.data(), end, t_s) - t_.data()) - 1;
  if (i > n_ - 2) i = n_ - 2;
  return evaluate_segment(i, t_s - t_[i]);
}

}  // namespace omav
