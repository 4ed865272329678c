#pragma once
// `operator:` section → omav_fc's operator command socket (drivers/ops/unix_command_server.hpp;
// docs/operator-protocol.md): socket path, file mode (octal) and group, client limits.
// omav_ctl reads socket_path from the same section (--config). Start-up only; every error is
// a ConfigError naming the file and key.
#include "app/config/key_schema.hpp"
#include "app/config/yaml_reader.hpp"
#include "drivers/ops/unix_command_server.hpp"

namespace omav::config {

/// The shipped config's operator.socket_path; omav_ctl's default without --config.
inline constexpr const char* kDefaultOperatorSocketPath = "/run/omav/omav_fc.sock";

struct OperatorConfig {
  drivers::ops::UnixCommandServerParams server;
  int trajectory_slots{3};   // `track FILE` trajectories held at once (3.5 MB each, start-up)
};

OperatorConfig parse_operator(const YamlNode& root);
/// The keys of `operator:` (config_keys.hpp), declared next to the parser.
KeyField operator_keys();

}  // namespace omav::config
