#include "drivers/dds/dds_state_input.hpp"

#include <time.h>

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

DdsStateInput::~DdsStateInput() {
  if (listener_ != nullptr) {
    dds_set_listener(reader_.handle(), nullptr);  // returns once no callback is running
    dds_delete_listener(listener_);
  }
}

int DdsStateInput::poll(std::int64_t now_ns) {
  if (polling_.test_and_set(std::memory_order_acquire)) {
    bump(overlaps_);
    return 0;
  }
  accepted_now_ = 0;
  reader_.take<nav_msgs_msg_dds__Odometry_>(
      [&](const nav_msgs_msg_dds__Odometry_& m, const dds_sample_info_t&) { handle(m, now_ns); });
  resyncs_.store(clock_.resyncs(), std::memory_order_relaxed);
  if (clock_.ready()) {
    offset_ns_.store(clock_.offset_ns(), std::memory_order_relaxed);
    offset_ready_.store(true, std::memory_order_release);
  }
  const int n = accepted_now_;
  polling_.clear(std::memory_order_release);
  return n;
}

namespace {
void on_odometry(dds_entity_t, void* arg) {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  static_cast<DdsStateInput*>(arg)->poll(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}
}  // namespace

void DdsStateInput::enable_listener() {
  if (listener_ != nullptr) return;
  listener_ = dds_create_listener(this);
  if (listener_ == nullptr) throw DdsError("dds_create_listener(odometry)", DDS_RETCODE_OUT_OF_RESOURCES);
  dds_lset_data_available(listener_, on_odometry);
  const dds_return_t rc = dds_set_listener(reader_.handle(), listener_);
  if (rc < 0) {
    dds_delete_listener(listener_);
    listener_ = nullptr;
    throw DdsError("dds_set_listener(odometry)", rc);
  }
  // Samples that arrived before the listener was set raise no new data_available.
  on_odometry(reader_.handle(), this);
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
