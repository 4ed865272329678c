#pragma once
// Quaternion helpers. Hamilton convention, q = [w x y z] (paper eq. 1), unit quaternions
// rotate body-frame vectors into the world frame: v_W = q ⊗ v_B ⊗ q⁻¹ (eq. 3).
// All functions are noexcept, allocation-free and safe to call from real-time threads.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace omav {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

/// Skew-symmetric matrix [v]× such that [v]× a = v × a.
inline Mat3 skew(const Vec3& v) noexcept {
  Mat3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

/// [w x y z] coefficients of q (Eigen stores x y z w internally).
inline Vec4 to_wxyz(const Quat& q) noexcept { return Vec4(q.w(), q.x(), q.y(), q.z()); }
inline Quat from_wxyz(const Vec4& c) noexcept { return Quat(c(0), c(1), c(2), c(3)); }

/// Rotate a body-frame vector into the world frame (eq. 3).
inline Vec3 rotate(const Quat& q_WB, const Vec3& v_B) noexcept { return q_WB * v_B; }

/// Quaternion exponential of a rotation vector phi (axis·angle): exp(phi/2).
inline Quat quat_exp(const Vec3& phi) noexcept {
  const double angle = phi.norm();
  const double half = 0.5 * angle;
  // sin(x)/x series below 1e-6 keeps the result exact to double precision.
  const double s = angle < 1e-6 ? 0.5 - angle * angle / 48.0 : std::sin(half) / angle;
  return Quat(std::cos(half), s * phi.x(), s * phi.y(), s * phi.z());
}

/// Rotation vector of a unit quaternion (inverse of quat_exp), angle in [0, π].
inline Vec3 quat_log(const Quat& q_in) noexcept {
  Quat q = q_in;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation
  const Vec3 v = q.vec();
  const double vn = v.norm();
  if (vn < 1e-9) return 2.0 * v / q.w();  // first-order, exact to ~1e-18
  const double angle = 2.0 * std::atan2(vn, q.w());
  return angle / vn * v;
}

/// Attitude error of paper eq. (13): vector part of q_Δ = q ⊗ q_r⁻¹, sign chosen so
/// that q_w,Δ ≥ 0 (the shortest rotation, so the error is continuous near the reference).
inline Vec3 quat_error(const Quat& q, const Quat& q_r) noexcept {
  const Quat d = q * q_r.conjugate();
  return d.w() >= 0.0 ? Vec3(d.vec()) : Vec3(-d.vec());
}

/// Time derivative of q for body rate w_B (eq. 5): q̇ = ½ q ⊗ [0, w_B].
inline Vec4 quat_derivative(const Vec4& q_wxyz, const Vec3& w_B) noexcept {
  const double w = q_wxyz(0), x = q_wxyz(1), y = q_wxyz(2), z = q_wxyz(3);
  return 0.5 * Vec4(-x * w_B.x() - y * w_B.y() - z * w_B.z(),
                    w * w_B.x() + y * w_B.z() - z * w_B.y(),
                    w * w_B.y() - x * w_B.z() + z * w_B.x(),
                    w * w_B.z() + x * w_B.y() - y * w_B.x());
}

/// ZYX (yaw-pitch-roll) Euler angles [yaw, pitch, roll] in rad, as the paper reports.
inline Vec3 euler_zyx(const Quat& q_in) noexcept {
  const Quat q = q_in.normalized();
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  double sp = 2.0 * (w * y - z * x);
  sp = sp > 1.0 ? 1.0 : (sp < -1.0 ? -1.0 : sp);
  const double pitch = std::asin(sp);
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  return Vec3(yaw, pitch, roll);
}

/// Quaternion from ZYX Euler angles: q = Rz(yaw) Ry(pitch) Rx(roll).
inline Quat quat_from_euler_zyx(double yaw, double pitch, double roll) noexcept {
  return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
              Eigen::AngleAxisd(roll, Vec3::UnitX()));
}

/// Wrap an angle to (-π, π].
inline double wrap_pi(double a) noexcept {
  constexpr double kPi = 3.14159265358979323846;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace omav
