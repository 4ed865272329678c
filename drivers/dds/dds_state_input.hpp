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
// Who calls poll(): the owner's DDS thread (woken by a waitset), or, after enable_listener(),
// Cyclone itself in the thread that delivers the sample (its receive thread for a remote
// writer, the writer's thread for one in this process): one hand-over less, so the sample
// reaches the control thread at the receive thread's priority (docs/ros2-wire.md). Never both.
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
  ~DdsStateInput() override;
  DdsStateInput(const DdsStateInput&) = delete;
  DdsStateInput& operator=(const DdsStateInput&) = delete;
  /// DDS thread: handle every waiting sample (see above); returns how many were accepted.
  /// Not after enable_listener().
  int poll(std::int64_t now_ns);
  /// From now on Cyclone calls poll(CLOCK_MONOTONIC now) on data_available (throws DdsError).
  void enable_listener();
  bool listener_enabled() const noexcept { return listener_ != nullptr; }
  /// The newest poll()'s offset (0 before any) and resync count, from any thread.
  std::int64_t published_offset_ns() const noexcept { return offset_ns_.load(std::memory_order_relaxed); }
  std::uint64_t published_resyncs() const noexcept { return resyncs_.load(std::memory_order_relaxed); }
  /// poll() calls that found another one running (expected 0: see polling_).
  std::uint64_t poll_overlaps() const noexcept { return overlaps_.load(std::memory_order_relaxed); }
  /// The sender-clock offset of the newest poll(), from any thread (false until the
  /// estimate is ready).
  bool offset_ns(std::int64_t& out) const noexcept {
    if (!offset_ready_.load(std::memory_order_acquire)) return false;
    out = offset_ns_.load(std::memory_order_relaxed);
    return true;
  }
  /// Control thread: the newest accepted sample (stamp on omav's time base).
  bool read_latest(hal::StateMeasurement& out) noexcept override { return slot_.read(out); }
  const DdsStateCounters& counters() const noexcept { return c_; }
  /// Only from the thread that polls (or after the listener is gone): use offset_ns() elsewhere.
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
  std::atomic<bool> offset_ready_{false};
  std::atomic<std::int64_t> offset_ns_{0};
  dds_listener_t* listener_{nullptr};
  // Cyclone serialises a reader's listener calls; this only proves it (a second concurrent
  // caller leaves the samples to the running take, counted).
  std::atomic_flag polling_ = ATOMIC_FLAG_INIT;
  std::atomic<std::uint64_t> overlaps_{0};
  std::atomic<std::uint64_t> resyncs_{0};
};

}  // namespace omav::dds
