#include "drivers/dds/ros2_topics.hpp"

#include <diagnostic_msgs/msg/DiagnosticStatus.h>
#include <geometry_msgs/msg/PoseStamped.h>
#include <geometry_msgs/msg/WrenchStamped.h>
#include <nav_msgs/msg/Odometry.h>
#include <nav_msgs/msg/Path.h>
#include <sensor_msgs/msg/JointState.h>
#include <std_msgs/msg/String.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectory.h>

namespace omav::dds {

const TopicSpec kOdometryTopic{"odometry", "nav_msgs/msg/Odometry",
                               &nav_msgs_msg_dds__Odometry__desc, Reliability::kBestEffort,
                               Direction::kIn};
const TopicSpec kTrajectoryTopic{"command/trajectory", "trajectory_msgs/msg/MultiDOFJointTrajectory",
                                 &trajectory_msgs_msg_dds__MultiDOFJointTrajectory__desc,
                                 Reliability::kReliable, Direction::kIn};
const TopicSpec kPoseCommandTopic{"command/pose", "geometry_msgs/msg/PoseStamped",
                                  &geometry_msgs_msg_dds__PoseStamped__desc, Reliability::kReliable,
                                  Direction::kIn};
const TopicSpec kOperatorCommandTopic{"command/operator", "std_msgs/msg/String",
                                      &std_msgs_msg_dds__String__desc, Reliability::kReliable,
                                      Direction::kIn};
const TopicSpec kCommandReplyTopic{"command/reply", "std_msgs/msg/String",
                                   &std_msgs_msg_dds__String__desc, Reliability::kReliable,
                                   Direction::kOut};
const TopicSpec kStatusTopic{"status", "diagnostic_msgs/msg/DiagnosticStatus",
                             &diagnostic_msgs_msg_dds__DiagnosticStatus__desc,
                             Reliability::kReliable, Direction::kOut};
const TopicSpec kPredictedPathTopic{"predicted_path", "nav_msgs/msg/Path",
                                    &nav_msgs_msg_dds__Path__desc, Reliability::kReliable,
                                    Direction::kOut};
const TopicSpec kReferenceTopic{"reference", "geometry_msgs/msg/PoseStamped",
                                &geometry_msgs_msg_dds__PoseStamped__desc, Reliability::kBestEffort,
                                Direction::kOut};
const TopicSpec kWrenchTopic{"wrench", "geometry_msgs/msg/WrenchStamped",
                             &geometry_msgs_msg_dds__WrenchStamped__desc, Reliability::kBestEffort,
                             Direction::kOut};
const TopicSpec kDisturbanceTopic{"disturbance", "geometry_msgs/msg/WrenchStamped",
                                  &geometry_msgs_msg_dds__WrenchStamped__desc,
                                  Reliability::kBestEffort, Direction::kOut};
const TopicSpec kActuatorsTopic{"actuators", "sensor_msgs/msg/JointState",
                                &sensor_msgs_msg_dds__JointState__desc, Reliability::kBestEffort,
                                Direction::kOut};

const TopicSpec* const kAllTopics[kTopicCount] = {
    &kOdometryTopic,     &kTrajectoryTopic, &kPoseCommandTopic, &kOperatorCommandTopic,
    &kCommandReplyTopic, &kStatusTopic,     &kPredictedPathTopic, &kReferenceTopic,
    &kWrenchTopic,       &kDisturbanceTopic, &kActuatorsTopic};

}  // namespace omav::dds
