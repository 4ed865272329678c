#pragma once
// can_plant_emulator --state-out dds|both: the plant's state as ROS 2 nav_msgs/Odometry on
// rt/<dds.namespace>/odometry (issue 13's plant bridge over CAN; docs/ros2-wire.md), the
// same topic, QoS (best effort, keep last 5) and frames as omav_fc's simulated mocap: pose
// of dds.body_frame_id in dds.world_frame_id, twist in the body frame (REP 105), header.stamp
// the sample's instant on this process's CLOCK_MONOTONIC (the sender's clock: omav_fc maps it
// with its offset estimate). A non-real-time publisher (Cyclone allocates inside write()); the
// emulator is not one of omav_fc's monitored threads.
// Lifecycle: open() at start-up (joins the domain, creates the writer; throws with the reason),
// publish() per state sample. Without Cyclone DDS (-DOMAV_DDS=OFF) open() refuses.
#include <cstdint>
#include <memory>
#include <string>

#include "app/config/dds_config.hpp"
#include "core/model/rigid_body.hpp"

namespace omav::emu {

class OdometryOut {
 public:
  OdometryOut();
  ~OdometryOut();
  OdometryOut(const OdometryOut&) = delete;
  OdometryOut& operator=(const OdometryOut&) = delete;

  /// Start-up: domain cfg.domain_id, namespace cfg.ns. CYCLONEDDS_URI unset: the loopback-only
  /// configuration of the source tree is set first (a test tool sends on lo only). Throws
  /// std::runtime_error naming what failed.
  void open(const config::DdsConfig& cfg);
  /// One sample: x at stamp_ns (CLOCK_MONOTONIC). False on a Cyclone error (counted).
  bool publish(const RigidBodyState& x, std::int64_t stamp_ns) noexcept;
  std::uint64_t published() const noexcept { return published_; }
  std::uint64_t errors() const noexcept { return errors_; }
  /// Readers matched now (omav_fc's DDS state input once discovery has run).
  std::uint32_t matched() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t published_{0}, errors_{0};
};

}  // namespace omav::emu
