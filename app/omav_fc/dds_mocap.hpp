#pragma once
// `omav_fc --hal sim --state dds`: the simulated vehicle's "motion capture" over ROS 2
// (issue 13's plant bridge, in-process form; docs/ros2-wire.md "In omav_fc"). A non-real-time
// thread with a DDS participant of its own (another ROS node as far as DDS is concerned)
// takes each new state sample of the sim world (SimWorld::state_input(): this thread is then
// its one reader, the allocation thread reads the DDS odometry instead) and publishes it as
// nav_msgs/Odometry on rt/<ns>/odometry: pose in the world frame, twist in the body frame
// (REP 105), header.stamp on this host's CLOCK_MONOTONIC. The actuator commands reach the
// world as before (SimWorld::actuator_output()), so the whole state path of the loop goes
// through Cyclone DDS: world sample → Odometry → DdsStateInput → allocation thread.
// The fault odometry-vanish@T (flight time) deletes the writer and the participant at T.
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "app/config/dds_config.hpp"
#include "hal/state_input.hpp"
#include "hal/time_base.hpp"

namespace omav::fc {

class DdsMocap {
 public:
  /// Start-up: a participant on cfg's domain and an odometry writer. vanish_at_s < 0: never.
  /// sample_period_ns: the world's state period (its samples fall on multiples of it in runtime
  /// time: the thread wakes just after each one instead of polling all the time).
  DdsMocap(const config::DdsConfig& cfg, hal::StateInput& world_samples, std::int64_t sample_period_ns,
           double vanish_at_s);
  ~DdsMocap();
  DdsMocap(const DdsMocap&) = delete;
  DdsMocap& operator=(const DdsMocap&) = delete;

  /// tb: the runtime's time base; takeoff_ns: the runtime time of the newest take-off (< 0:
  /// not flying), for the vanish fault.
  void start(const hal::TimeBase& tb, const std::atomic<std::int64_t>& takeoff_ns);
  void stop();
  std::uint64_t published() const noexcept { return published_.load(std::memory_order_relaxed); }
  bool vanished() const noexcept { return vanished_.load(std::memory_order_relaxed); }
  /// The thread's dds.cpu affinity was refused (it then runs on any CPU).
  bool pin_refused() const noexcept { return pin_refused_.load(std::memory_order_relaxed); }

 private:
  struct Impl;
  void loop(const hal::TimeBase tb, const std::atomic<std::int64_t>& takeoff_ns);
  std::unique_ptr<Impl> impl_;
  hal::StateInput& samples_;
  int fifo_priority_;
  int cpu_;  // dds.cpu (-1: any)
  std::int64_t period_ns_;
  double vanish_at_s_;
  std::atomic<bool> stop_{false}, vanished_{false}, pin_refused_{false};
  std::atomic<std::uint64_t> published_{0};
  std::thread thread_;
};

}  // namespace omav::fc
