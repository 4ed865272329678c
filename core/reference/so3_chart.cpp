#include "core/reference/so3_chart.hpp"

#include <Eigen/LU>

namespace omav::so3 {

namespace {
using J = Jet<3>;

struct QuatJet {
  J w, x, y, z;
};

QuatJet mul(const QuatJet& a, const QuatJet& b) noexcept {  // Hamilton product
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

// Power-series coefficients in x = θ²:
//   cos(θ/2)     = Σ_k (−1)^k x^k / (4^k (2k)!)
//   sin(θ/2)/θ   = Σ_k (−1)^k x^k / (2 · 4^k (2k+1)!)
struct Series {
  double c[kSeriesTerms + 1]{};
  double s[kSeriesTerms + 1]{};
};

constexpr Series make_series() noexcept {
  Series r;
  r.c[0] = 1.0;
  r.s[0] = 0.5;
  for (int k = 1; k <= kSeriesTerms; ++k) {
    const double kk = static_cast<double>(k);
    r.c[k] = -r.c[k - 1] / (4.0 * (2.0 * kk - 1.0) * (2.0 * kk));
    r.s[k] = -r.s[k - 1] / (4.0 * (2.0 * kk) * (2.0 * kk + 1.0));
  }
  return r;
}

constexpr Series kSeries = make_series();  // compile time: no guard, no allocation

// f(x₀), f'(x₀), f''(x₀), f'''(x₀) of Σ a_k x^k (Horner per derivative order).
void derivatives(const double* a, double x0, double out[4]) noexcept {
  for (int m = 0; m <= 3; ++m) {
    double acc = 0.0;
    for (int k = kSeriesTerms; k >= m; --k) {
      double falling = 1.0;  // k (k−1) ... (k−m+1)
      for (int i = 0; i < m; ++i) falling *= static_cast<double>(k - i);
      acc = acc * x0 + a[k] * falling;
    }
    out[m] = acc;
  }
}

// f(x) for a jet x, by Taylor composition: f(x₀ + δ) = Σ_m f⁽ᵐ⁾(x₀) δᵐ / m!, δ = x − x₀.
J compose(const double f[4], const J& x) noexcept {
  J d = x;
  d.c[0] = 0.0;
  const J d2 = d * d;
  const J d3 = d2 * d;
  return J::constant(f[0]) + d * f[1] + d2 * (f[2] / 2.0) + d3 * (f[3] / 6.0);
}

// Exp(φ(t+h)) as a jet in h.
QuatJet exp_jet(const J phi[3]) noexcept {
  const J x = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2];
  double fc[4], fs[4];
  derivatives(kSeries.c, x.c[0], fc);
  derivatives(kSeries.s, x.c[0], fs);
  const J c = compose(fc, x);
  const J s = compose(fs, x);
  return {c, s * phi[0], s * phi[1], s * phi[2]};
}

void chart_jet(const Vec3& phi, const ChartRates& r, J out[3]) noexcept {
  for (int k = 0; k < 3; ++k) {
    out[k].c[0] = phi(k);
    out[k].c[1] = r.d1(k);
    out[k].c[2] = r.d2(k) / 2.0;
    out[k].c[3] = r.d3(k) / 6.0;
  }
}
}  // namespace

Quat chart_exp(const Vec3& phi) noexcept {
  double fc[4], fs[4];
  const double x = phi.squaredNorm();
  derivatives(kSeries.c, x, fc);
  derivatives(kSeries.s, x, fs);
  return Quat(fc[0], fs[0] * phi.x(), fs[0] * phi.y(), fs[0] * phi.z());
}

BodyRates body_rates(const Vec3& phi, const ChartRates& r) noexcept {
  J p[3];
  chart_jet(phi, r, p);
  const QuatJet q = exp_jet(p);
  // ω_B = 2 Im(q* ⊗ q̇): the jet of order 2 of the product gives ω, ω̇, ω̈ (as harmonic_reference).
  const QuatJet qc{q.w, -q.x, -q.y, -q.z};
  const QuatJet qd{q.w.dt(), q.x.dt(), q.y.dt(), q.z.dt()};
  const QuatJet om = mul(qc, qd);
  const J* wv[3] = {&om.x, &om.y, &om.z};
  BodyRates b;
  for (int k = 0; k < 3; ++k) {
    b.w_B_rad_s(k) = 2.0 * wv[k]->derivative(0);
    b.wdot_B_rad_s2(k) = 2.0 * wv[k]->derivative(1);
    b.wddot_B_rad_s3(k) = 2.0 * wv[k]->derivative(2);
  }
  return b;
}

ChartRates chart_rates(const Vec3& phi, const BodyRates& b) noexcept {
  // J_r(φ), column by column: ω is linear in φ̇ (with φ̈ = φ⃛ = 0 it is all of ω).
  Mat3 Jr;
  for (int k = 0; k < 3; ++k) {
    ChartRates unit;
    unit.d1 = Vec3::Unit(k);
    Jr.col(k) = body_rates(phi, unit).w_B_rad_s;
  }
  const Mat3 Jr_inv = Jr.inverse();  // fixed-size 3×3: closed form, no allocation
  ChartRates r;
  r.d1 = Jr_inv * b.w_B_rad_s;
  r.d2 = Jr_inv * (b.wdot_B_rad_s2 - body_rates(phi, r).wdot_B_rad_s2);    // φ̈ = 0 here
  r.d3 = Jr_inv * (b.wddot_B_rad_s3 - body_rates(phi, r).wddot_B_rad_s3);  // φ⃛ = 0 here
  return r;
}

}  // namespace omav::so3
