#pragma once
// hal::StateInput over ROS 2 odometry (rt/<ns>/odometry, nav_msgs/Odometry, best effort).
// Two threads:
//   poll(now_ns)     the DDS thread (not real-time: Cyclone allocates and locks): takes every
//                    waiting sample and, in this order, per sample
//                      0. checks the frames against the expected ones, when given  (wrong_frame)
//                      1. converts it (odometry_conversion.hpp)      (non_finite, quaternion, bad_stamp)
//                      2. checks plausibility (udp_state's limits)   (implausible)
//                      3. maps header.stamp to omav time (sender_clock.hpp) and checks its age
//                         against now_ns (udp_state's StampLimits)  (stamp_future, stamp_too_old)
//                    and publishes the newest accepted one (LatestSlot, latest wins).
//   read_latest()    the control thread: noexcept, wait-free, no heap, no lock.
// received = accepted + every rejection above. seq counts accepted samples (from 1).
// Construct at start-up (throws DdsError like Reader).
#include <atomic>
#include <cstdint>
#include <string>

#include "drivers/dds/latest_slot.hpp"
#include "drivers/dds/odometry_conversion.hpp"
#include "drivers/dds/participant.hpp"
#include "drivers/dds/sender_clock.hpp"
#include "drivers/udp_state/state_checks.hpp"
#include "hal/state_input.hpp"

namespace omav::dds {

struct DdsStateParams {
  // header.frame_id / child_frame_id a sample must carry ("" = any): a source publishing in
  // another frame (an odom frame that is not omav's world, a camera link) is refused.
  std::string frame_id;
  std::string child_frame_id;
  OdometryParams odometry;
  drivers::udp_state::PlausibilityLimits limits;
  drivers::udp_state::StampLimits stamp;
  SenderClockParams clock;
};

/// Written by the DDS thread, readable from any thread (relaxed).
struct DdsStateCounters {
  std::atomic<std::uint64_t> received{0}, accepted{0}, wrong_frame{0}, non_finite{0}, quaternion{0},
      bad_stamp{0}, implausible{0}, stamp_future{0}, stamp_too_old{0};
};

class DdsStateInput final : public hal::StateInput {
 public:
  DdsStateInput(const Participant& p, const DdsStateParams& params);
  /// DDS thread: handle every waiting sample (see above); returns how many were accepted.
  int poll(std::int64_t now_ns);
  /// Control thread: the newest accepted sample (stamp on omav's time base).
  bool read_latest(hal::StateMeasurement& out) noexcept override { return slot_.read(out); }
  const DdsStateCounters& counters() const noexcept { return c_; }
  const SenderClockMap& clock_map() const noexcept { return clock_; }
  const Reader& reader() const noexcept { return reader_; }

 private:
  void handle(const nav_msgs_msg_dds__Odometry_& msg, std::int64_t now_ns) noexcept;
  DdsStateParams p_;
  Reader reader_;
  SenderClockMap clock_;
  LatestSlot<hal::StateMeasurement> slot_;
  std::uint32_t seq_{0};
  int accepted_now_{0};
  DdsStateCounters c_;
};

}  // namespace omav::dds
