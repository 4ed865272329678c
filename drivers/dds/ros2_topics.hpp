#pragma once
// The ROS 2 topics omav speaks (docs/ros2-wire.md: the topic table and the QoS table).
// Names are relative to the namespace (DdsParams::ns): DDS topic rt/<ns>/<name>.
// QoS as ROS 2 users expect it: every endpoint KEEP_LAST, VOLATILE, XCDR1 (plain CDR);
//   best effort  (rclcpp::SensorDataQoS, depth DdsParams::sensor_depth): odometry in, and the
//                outputs at the control rate whose newest sample is all that matters
//   reliable     (rclcpp's default QoS, depth DdsParams::reliable_depth): commands,
//                trajectories, replies, status, the predicted path
#include <cstddef>
#include <cstdint>

#include <dds/dds.h>

namespace omav::dds {

enum class Reliability : std::uint8_t { kBestEffort, kReliable };
enum class Direction : std::uint8_t { kIn, kOut };

struct TopicSpec {
  const char* name;                  // relative ROS 2 name, e.g. "odometry"
  const char* ros2_type;             // as ros2 shows it, e.g. "nav_msgs/msg/Odometry"
  const dds_topic_descriptor_t* type;
  Reliability reliability;
  Direction direction;               // seen from omav
};

// In (omav reads).
extern const TopicSpec kOdometryTopic;          // odometry            nav_msgs/msg/Odometry
extern const TopicSpec kTrajectoryTopic;        // command/trajectory  trajectory_msgs/msg/MultiDOFJointTrajectory
extern const TopicSpec kPoseCommandTopic;       // command/pose        geometry_msgs/msg/PoseStamped
extern const TopicSpec kOperatorCommandTopic;   // command/operator    std_msgs/msg/String
// Out (omav writes).
extern const TopicSpec kCommandReplyTopic;      // command/reply       std_msgs/msg/String
extern const TopicSpec kStatusTopic;            // status              diagnostic_msgs/msg/DiagnosticStatus
extern const TopicSpec kPredictedPathTopic;     // predicted_path      nav_msgs/msg/Path
extern const TopicSpec kReferenceTopic;         // reference           geometry_msgs/msg/PoseStamped
extern const TopicSpec kWrenchTopic;            // wrench              geometry_msgs/msg/WrenchStamped
extern const TopicSpec kDisturbanceTopic;       // disturbance         geometry_msgs/msg/WrenchStamped
extern const TopicSpec kActuatorsTopic;         // actuators           sensor_msgs/msg/JointState

/// All of the above, inputs first.
inline constexpr std::size_t kTopicCount = 11;
extern const TopicSpec* const kAllTopics[kTopicCount];

}  // namespace omav::dds
