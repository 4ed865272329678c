#pragma once
// What every DDS test does before its first participant: the loopback-only configuration
// (config/cyclonedds-loopback.xml, through omav::dds::use_loopback_config) and a domain id of
// its own, so two test processes running at once (ctest -j) do not hear each other.
#include <unistd.h>

#include <cstdint>

#include "drivers/dds/dds_loopback.hpp"
#include "drivers/dds/dds_params.hpp"

namespace omav::test {

/// A domain id in 100..199 from the process id (the ports of domain d are 7400 + 250 d + ...,
/// all below 65535 for d ≤ 232).
inline std::uint32_t test_domain_id() noexcept {
  return 100u + static_cast<std::uint32_t>(getpid()) % 100u;
}

/// use_loopback_config(extra), then DdsParams with the defaults but test_domain_id().
inline dds::DdsParams loopback_params(const std::string& extra = "") {
  dds::use_loopback_config(extra);
  dds::DdsParams p;
  p.domain_id = test_domain_id();
  return p;
}

}  // namespace omav::test
