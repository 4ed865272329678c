#include "core/math/quaternion.hpp"

#include <gtest/gtest.h>

#include <random>

namespace omav {
namespace {

Quat random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized();
}

TEST(Quaternion, ExpIsInverseOfLog) {
  std::mt19937 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Quat q = random_unit(rng);
    const Quat r = quat_exp(quat_log(q));
    EXPECT_NEAR(std::abs(q.dot(r)), 1.0, 1e-12);
  }
}

TEST(Quaternion, ExpMatchesAngleAxis) {
  const Vec3 axis = Vec3(1.0, -2.0, 0.5).normalized();
  for (double angle : {0.0, 1e-8, 1e-3, 0.7, 3.0}) {
    const Quat q = quat_exp(angle * axis);
    const Quat ref(Eigen::AngleAxisd(angle, axis));
    EXPECT_NEAR(std::abs(q.dot(ref)), 1.0, 1e-14) << angle;
  }
}

TEST(Quaternion, RotateFollowsEq3) {
  // v_W = q ⊗ [0 v_B] ⊗ q⁻¹ computed with explicit Hamilton products.
  std::mt19937 rng(2);
  for (int i = 0; i < 50; ++i) {
    const Quat q = random_unit(rng);
    const Vec3 v(0.3, -1.2, 2.0);
    const Quat p = q * Quat(0.0, v.x(), v.y(), v.z()) * q.conjugate();
    EXPECT_NEAR((rotate(q, v) - p.vec()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(p.w(), 0.0, 1e-12);
  }
}

TEST(Quaternion, ErrorOfEq13IsVectorPartOfDifference) {
  // A small rotation phi applied on the left of q_r gives q_err ≈ phi/2.
  const Quat q_r = quat_from_euler_zyx(0.4, -0.2, 0.1);
  const Vec3 phi(0.01, -0.02, 0.015);
  const Quat q = quat_exp(phi) * q_r;
  EXPECT_NEAR((quat_error(q, q_r) - 0.5 * phi).norm(), 0.0, 1e-6);
  // Sign invariance: −q is the same attitude.
  Quat qn = q;
  qn.coeffs() = -qn.coeffs();
  EXPECT_NEAR((quat_error(qn, q_r) - quat_error(q, q_r)).norm(), 0.0, 1e-15);
}

TEST(Quaternion, DerivativeMatchesFiniteDifferenceOfBodyRateRotation) {
  const Quat q = quat_from_euler_zyx(0.3, 0.2, -0.5);
  const Vec3 w_B(0.4, -1.1, 0.7);
  const double h = 1e-6;
  const Quat q_next = q * quat_exp(w_B * h);  // body-frame rate: right multiplication
  const Vec4 fd = (to_wxyz(q_next) - to_wxyz(q)) / h;
  EXPECT_NEAR((quat_derivative(to_wxyz(q), w_B) - fd).norm(), 0.0, 1e-5);
}

TEST(Quaternion, EulerZyxRoundTrip) {
  for (double yaw : {-3.0, -0.5, 0.0, 1.2, 3.1})
    for (double pitch : {-1.4, -0.3, 0.0, 0.8})
      for (double roll : {-2.5, 0.0, 0.6}) {
        const Vec3 e = euler_zyx(quat_from_euler_zyx(yaw, pitch, roll));
        EXPECT_NEAR(e(0), yaw, 1e-10);
        EXPECT_NEAR(e(1), pitch, 1e-10);
        EXPECT_NEAR(e(2), roll, 1e-10);
      }
}

TEST(Quaternion, WrapPi) {
  EXPECT_NEAR(wrap_pi(3.5), 3.5 - 2.0 * M_PI, 1e-15);
  EXPECT_NEAR(wrap_pi(-3.5), -3.5 + 2.0 * M_PI, 1e-15);
  EXPECT_NEAR(wrap_pi(0.25), 0.25, 1e-15);
}

}  // namespace
}  // namespace omav
