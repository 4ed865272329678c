#pragma once
// `dds:` section → omav_fc's ROS 2 / DDS node (docs/ros2-wire.md; drivers/dds): whether it
// runs, the ROS domain and namespace, the frames odometry must carry, the sender-clock
// estimate, the odometry stamp limits and the output rates. Plain data: app/omav_fc maps it
// onto drivers/dds' DdsParams / DdsStateParams (so this library does not link Cyclone DDS).
// Start-up only; every error is a ConfigError naming the file, the key and the expected value.
#include <cstdint>
#include <string>

#include "app/config/key_schema.hpp"
#include "app/config/yaml_reader.hpp"

namespace omav::config {

struct DdsRatesHz {
  double status{10.0};           // diagnostic_msgs/DiagnosticStatus
  double predicted_path{10.0};   // nav_msgs/Path (the NMPC horizon, issue 13: 10 Hz)
  double reference{50.0};        // geometry_msgs/PoseStamped
  double wrench{50.0};           // geometry_msgs/WrenchStamped (commanded)
  double disturbance{50.0};      // geometry_msgs/WrenchStamped (estimated)
  double actuators{50.0};        // sensor_msgs/JointState
};

struct DdsConfig {
  bool enabled{false};              // start the DDS node (odometry is used only with --state dds)
  std::uint32_t domain_id{0};       // ROS_DOMAIN_ID, 0..232 (DDSI port mapping limit)
  std::string ns{"omav"};           // ROS 2 namespace: topics rt/<ns>/<name>
  std::string world_frame_id{"world"};     // odometry header.frame_id required; outputs' world frame
  std::string body_frame_id{"base_link"};  // odometry child_frame_id required; outputs' body frame
  bool sender_clock_estimate{true};  // map header.stamp with the least-delay offset estimate
                                     // (false: the sender stamps on this host's CLOCK_MONOTONIC)
  std::int64_t odometry_max_age_ns{100'000'000};        // older on arrival: stamp_too_old
  std::int64_t odometry_future_tolerance_ns{2'000'000}; // newer than now + this: stamp_future
  DdsRatesHz rates;
  double poll_rate_hz{1000.0};      // the DDS thread's loop: odometry hand-over delay <= 1/rate
  int fifo_priority{70};            // SCHED_FIFO of the odometry path's threads (io, sim mocap); 0: SCHED_OTHER
  int cpu{-1};                      // CPU of every DDS thread (io, command, sim mocap and Cyclone's own); -1: any
  // Who hands an odometry sample to the control threads: the io thread (woken by a waitset)
  // or a Cyclone listener in the thread that delivers it (one hop less: docs/ros2-wire.md).
  enum class OdometryHandover : std::uint8_t { kIoThread, kListener };
  OdometryHandover odometry_handover{OdometryHandover::kListener};
};

DdsConfig parse_dds(const YamlNode& root);
/// The keys of `dds:` (config_keys.hpp), declared next to the parser.
KeyField dds_keys();

}  // namespace omav::config
