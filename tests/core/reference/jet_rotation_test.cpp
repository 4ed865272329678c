#include "core/reference/jet_rotation.hpp"

#include <gtest/gtest.h>

namespace omav {
namespace {

// exp of a rotation-vector jet against quat_exp (core/math) at the value, and its time
// derivatives against central differences of quat_exp along ψ(t) = c0 + c1 t + c2 t² + c3 t³,
// on both sides of the series switch (u = 10) and up to 2π.
TEST(JetExp, MatchesQuatExpAndItsTimeDerivatives) {
  const Vec3 axis = Vec3(0.3, -0.8, 0.5).normalized();
  const Vec3 c1(0.4, 0.1, -0.3), c2(-0.2, 0.5, 0.1), c3(0.05, -0.1, 0.2);
  for (double angle : {0.0, 1e-7, 0.3, 2.0, std::sqrt(10.0) - 1e-6, std::sqrt(10.0) + 1e-6, 3.1,
                       4.5, 6.2}) {
    const Vec3 c0 = angle * axis;
    Jet3 psi[3];
    for (int i = 0; i < 3; ++i) psi[i].c = {c0(i), c1(i), c2(i), c3(i)};
    const JetQuat E = jet_exp(psi);
    EXPECT_LT(jet_value(E).angularDistance(quat_exp(c0)), 1e-14) << angle;
    EXPECT_NEAR((jet_value(E).coeffs() - quat_exp(c0).coeffs()).norm(), 0.0, 1e-14) << angle;
    const auto at = [&](double t) { return quat_exp(c0 + c1 * t + c2 * t * t + c3 * t * t * t).coeffs(); };
    constexpr double h = 1e-3;
    const Vec4 d1 = (at(h) - at(-h)) / (2 * h);
    const Vec4 d2 = (at(h) - 2 * at(0) + at(-h)) / (h * h);
    const Vec4 d3 = (at(2 * h) - 2 * at(h) + 2 * at(-h) - at(-2 * h)) / (2 * h * h * h);
    const Jet3* comp[4] = {&E.x, &E.y, &E.z, &E.w};  // Eigen coeffs order x y z w
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(comp[k]->derivative(1), d1(k), 1e-6) << angle;
      EXPECT_NEAR(comp[k]->derivative(2), d2(k), 1e-5) << angle;
      EXPECT_NEAR(comp[k]->derivative(3), d3(k), 1e-4) << angle;
    }
  }
}

}  // namespace
}  // namespace omav
