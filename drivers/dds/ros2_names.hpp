#pragma once
// ROS 2 names on the DDS wire, as rmw_cyclonedds_cpp builds them (docs/ros2-wire.md):
//   topic  "rt" + fully qualified ROS name   /omav/odometry   -> rt/omav/odometry
//   type   <pkg>::msg::dds_::<Name>_         nav_msgs/msg/Odometry -> nav_msgs::msg::dds_::Odometry_
// (service request/reply topics would be rq/<name>Request and rr/<name>Reply; omav uses none.)
// The type names are the idlc descriptors' (idl/<pkg>/msg/<Name>.idl declares the module path
// <pkg>::msg::dds_ and the struct <Name>_). Start-up only (allocates, throws).
#include <stdexcept>
#include <string>

namespace omav::dds {

/// A namespace or a relative name that ROS 2 would refuse: names the offending value.
class Ros2NameError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Checks a ROS 2 namespace given without slashes ("omav", "vehicle_1/omav"): tokens of
/// [A-Za-z0-9_], not starting with a digit, no empty token, no "__". Throws Ros2NameError
/// "ns 'X': reason".
void check_ros2_namespace(const std::string& ns);

/// The DDS topic name of the ROS 2 topic /<ns>/<name>, e.g. ("omav", "odometry") ->
/// "rt/omav/odometry". `name` is relative (no leading slash), checked as a namespace is.
std::string ros2_topic_name(const std::string& ns, const std::string& name);

/// The ROS 2 topic (as `ros2 topic list` shows it) of a DDS topic name: "rt/omav/odometry" ->
/// "/omav/odometry"; throws Ros2NameError when the name does not start with "rt/".
std::string ros2_visible_name(const std::string& dds_topic_name);

}  // namespace omav::dds
