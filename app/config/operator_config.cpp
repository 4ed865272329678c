#include "app/config/operator_config.hpp"

namespace omav::config {

OperatorConfig parse_operator(const YamlNode& root) {
  const YamlNode o = root.child("operator");
  OperatorConfig out;
  auto& p = out.server;
  p.socket_path = o.string("socket_path");
  if (p.socket_path.empty() || p.socket_path.size() > 107 || p.socket_path.front() != '/')
    o.fail("socket_path", "an absolute path of at most 107 bytes (a Unix socket address), got '" + p.socket_path + "'");

  // socket_mode: octal digits, e.g. 0660 or "0660" (YAML keeps the leading 0 as written).
  const std::string m = o.string("socket_mode");
  std::string digits = m.rfind("0o", 0) == 0 ? m.substr(2) : m;
  bool octal = !digits.empty() && digits.size() <= 4;
  unsigned mode = 0;
  for (char ch : digits) {
    octal = octal && ch >= '0' && ch <= '7';
    mode = mode * 8u + static_cast<unsigned>(ch - '0');
  }
  if (!octal || mode > 0777)
    o.fail("socket_mode", "an octal file mode 0000..0777 (e.g. 0660), got '" + m + "'");
  if ((mode & 0600u) != 0600u)
    o.fail("socket_mode", "a mode with read and write for the owner (0600 bits; omav_fc's user must reach its own "
                          "socket), got '" + m + "'");
  if ((mode & 0002u) != 0u)
    o.fail("socket_mode", "a mode without write for others (0002 lets every local user command the vehicle), got '" +
                              m + "'");
  p.socket_mode = mode;
  p.socket_group = o.string("socket_group");
  p.max_clients = o.integer("max_clients", 1, 64);
  // >= 256: the longest canonical command omav_ctl sends is 197 bytes ("track " + a 191-byte
  // path; a 7-number goto is at most 179), tests/app/ops/command_text_test.cpp.
  p.max_line_bytes = static_cast<std::size_t>(o.integer("max_line_bytes", 256, 4096));
  p.client_timeout_s = o.in_range("client_timeout_s", 0.01, 60.0);
  // >= 2: one being flown (or still read by the control half) and one to load the next into.
  out.trajectory_slots = o.integer("trajectory_slots", 2, 16);
  return out;
}

KeyField operator_keys() {
  using namespace keys;
  return key("operator", mapping({value("socket_path"), value("socket_mode"), value("socket_group"),
                                  value("max_clients"), value("max_line_bytes"), value("client_timeout_s"),
                                  value("trajectory_slots")}));
}

}  // namespace omav::config
