#pragma once
// Loopback-only DDS for tests and tools (docs/ros2-wire.md, "Loopback only"): sets
// CYCLONEDDS_URI to config/cyclonedds-loopback.xml (interface lo only, no multicast, unicast
// discovery to 127.0.0.1). Call it before the first Participant of the process: Cyclone reads
// the variable when it creates its first domain. Start-up only.
#include <string>

namespace omav::dds {

/// Absolute path of config/cyclonedds-loopback.xml in the source tree.
const char* loopback_config_path() noexcept;
/// "file://" + loopback_config_path(), followed by `extra` (an XML fragment, e.g. a
/// <Tracing> section) after a comma when extra is not empty.
std::string loopback_uri(const std::string& extra = "");
/// setenv("CYCLONEDDS_URI", loopback_uri(extra)), overwriting what was there. Throws
/// std::runtime_error naming the file when it does not exist.
void use_loopback_config(const std::string& extra = "");

}  // namespace omav::dds
