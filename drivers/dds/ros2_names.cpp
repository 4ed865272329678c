#include "drivers/dds/ros2_names.hpp"

#include <cctype>

namespace omav::dds {

namespace {

// The reason a name is not a valid ROS 2 namespace/relative name, or "" when it is.
std::string name_problem(const std::string& n) {
  if (n.empty()) return "empty";
  if (n.front() == '/' || n.back() == '/') return "leading or trailing '/' (give it without)";
  std::size_t start = 0;
  while (start <= n.size()) {
    const std::size_t end = n.find('/', start) == std::string::npos ? n.size() : n.find('/', start);
    const std::string token = n.substr(start, end - start);
    if (token.empty()) return "empty token ('//')";
    if (std::isdigit(static_cast<unsigned char>(token.front())) != 0)
      return "token '" + token + "' starts with a digit";
    for (const char c : token) {
      if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '_')
        return "character '" + std::string(1, c) + "' (allowed: A-Z a-z 0-9 _ /)";
    }
    if (token.find("__") != std::string::npos) return "'__' in token '" + token + "'";
    start = end + 1;
  }
  return "";
}

}  // namespace

void check_ros2_namespace(const std::string& ns) {
  const std::string why = name_problem(ns);
  if (!why.empty()) throw Ros2NameError("ns '" + ns + "': " + why);
}

std::string ros2_topic_name(const std::string& ns, const std::string& name) {
  check_ros2_namespace(ns);
  const std::string why = name_problem(name);
  if (!why.empty()) throw Ros2NameError("topic name '" + name + "': " + why);
  return "rt/" + ns + "/" + name;
}

std::string ros2_visible_name(const std::string& dds_topic_name) {
  if (dds_topic_name.rfind("rt/", 0) != 0)
    throw Ros2NameError("DDS topic '" + dds_topic_name + "': not a ROS 2 topic (no 'rt/' prefix)");
  return dds_topic_name.substr(2);
}

}  // namespace omav::dds
