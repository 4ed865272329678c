#pragma once
// The state omav_dds_peer publishes as odometry (dds_peer.cpp) and dds_wire_test.cpp expects.
#include <cstdint>

#include "core/model/rigid_body.hpp"

namespace omav::test {

inline constexpr std::int64_t kPeerStamp_ns = 1234567890123;  // 1234 s 567890123 ns

inline RigidBodyState peer_state() {
  RigidBodyState x;
  x.p_W_m = Vec3(0.5, -1.5, 2.25);
  x.q_WB = Quat(Eigen::AngleAxisd(0.7, Vec3(1.0, -2.0, 0.5).normalized()));
  x.v_B_m_s = Vec3(0.3, -0.2, 0.1);
  x.w_B_rad_s = Vec3(0.05, 0.1, -0.4);
  return x;
}

}  // namespace omav::test
