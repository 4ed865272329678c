#pragma once
// Parameters of the ROS 2 / DDS layer (docs/ros2-wire.md). Plain data with the defaults a
// ROS 2 user expects; the config section that fills it is the app's business.
#include <cstdint>
#include <string>

namespace omav::dds {

struct DdsParams {
  std::uint32_t domain_id{0};      // ROS_DOMAIN_ID of the ROS 2 side (0..232)
  std::string ns{"omav"};          // ROS 2 namespace, without slashes: topics rt/<ns>/<name>
  std::int32_t sensor_depth{5};    // KEEP_LAST depth of the best-effort (sensor-data) topics
  std::int32_t reliable_depth{10}; // KEEP_LAST depth of the reliable topics (rclcpp default)
};

}  // namespace omav::dds
