#include "drivers/dds/dds_state_input.hpp"

namespace omav::dds {

namespace {
void bump(std::atomic<std::uint64_t>& a) noexcept { a.fetch_add(1, std::memory_order_relaxed); }
// s matches the expected frame ("" = any); a null string matches only "".
bool frame_ok(const std::string& expected, const char* s) noexcept {
  return expected.empty() || (s != nullptr && expected == s);
}
}  // namespace

DdsStateInput::DdsStateInput(const Participant& p, const DdsStateParams& params)
    : p_(params), reader_(p, kOdometryTopic), clock_(params.clock) {}

int DdsStateInput::poll(std::int64_t now_ns) {
  accepted_now_ = 0;
  reader_.take<nav_msgs_msg_dds__Odometry_>(
      [&](const nav_msgs_msg_dds__Odometry_& m, const dds_sample_info_t&) { handle(m, now_ns); });
  return accepted_now_;
}

void DdsStateInput::handle(const nav_msgs_msg_dds__Odometry_& msg, std::int64_t now_ns) noexcept {
  using drivers::udp_state::Implausible;
  using drivers::udp_state::StampVerdict;
  bump(c_.received);
  if (!frame_ok(p_.frame_id, msg.header.frame_id) || !frame_ok(p_.child_frame_id, msg.child_frame_id)) {
    bump(c_.wrong_frame);
    return;
  }
  OdometrySample s;
  switch (odometry_to_sample(msg, p_.odometry, s)) {
    case OdometryError::kNone: break;
    case OdometryError::kNonFinite: bump(c_.non_finite); return;
    case OdometryError::kQuaternionNotUnit: bump(c_.quaternion); return;
    case OdometryError::kBadStamp: bump(c_.bad_stamp); return;
  }
  if (drivers::udp_state::check_plausible(s.m.x, p_.limits) != Implausible::kNone) {
    bump(c_.implausible);
    return;
  }
  clock_.observe(s.sender_stamp_ns, now_ns);
  s.m.stamp_ns = clock_.to_local(s.sender_stamp_ns);
  switch (drivers::udp_state::check_stamp(s.m.stamp_ns, now_ns, p_.stamp)) {
    case StampVerdict::kOk: break;
    case StampVerdict::kFuture: bump(c_.stamp_future); return;
    case StampVerdict::kTooOld: bump(c_.stamp_too_old); return;
  }
  s.m.seq = ++seq_;
  slot_.publish(s.m);
  bump(c_.accepted);
  ++accepted_now_;
}

}  // namespace omav::dds
