// ROS 2 names on the DDS wire (drivers/dds/ros2_names.hpp): rt/<ns>/<name>, and the refusals.
#include <gtest/gtest.h>

#include <string>

#include "drivers/dds/ros2_names.hpp"
#include "drivers/dds/ros2_topics.hpp"

namespace omav::dds {
namespace {

TEST(Ros2Names, TopicIsRtPrefixedFullyQualifiedName) {
  EXPECT_EQ(ros2_topic_name("omav", "odometry"), "rt/omav/odometry");
  EXPECT_EQ(ros2_topic_name("omav", "command/trajectory"), "rt/omav/command/trajectory");
  EXPECT_EQ(ros2_topic_name("fleet/omav_2", "status"), "rt/fleet/omav_2/status");
  EXPECT_EQ(ros2_visible_name("rt/omav/odometry"), "/omav/odometry");
}

std::string refusal(const std::string& ns, const std::string& name) {
  try {
    ros2_topic_name(ns, name);
  } catch (const Ros2NameError& e) {
    return e.what();
  }
  return "";
}

TEST(Ros2Names, BadNamespacesAndNamesAreRefusedNamingTheValue) {
  EXPECT_EQ(refusal("", "odometry"), "ns '': empty");
  EXPECT_EQ(refusal("/omav", "odometry"), "ns '/omav': leading or trailing '/' (give it without)");
  EXPECT_EQ(refusal("2omav", "odometry"), "ns '2omav': token '2omav' starts with a digit");
  EXPECT_EQ(refusal("om-av", "odometry"), "ns 'om-av': character '-' (allowed: A-Z a-z 0-9 _ /)");
  EXPECT_EQ(refusal("a//b", "odometry"), "ns 'a//b': empty token ('//')");
  EXPECT_EQ(refusal("a__b", "odometry"), "ns 'a__b': '__' in token 'a__b'");
  EXPECT_EQ(refusal("omav", "odo metry"), "topic name 'odo metry': character ' ' (allowed: A-Z a-z 0-9 _ /)");
  EXPECT_THROW(ros2_visible_name("rq/omav/xRequest"), Ros2NameError);
}

TEST(Ros2Names, EveryTopicOfTheTableIsAValidRelativeName) {
  for (const TopicSpec* t : kAllTopics) {
    EXPECT_NO_THROW(ros2_topic_name("omav", t->name)) << t->name;
  }
}

}  // namespace
}  // namespace omav::dds
