#pragma once
// What every DDS test does before its first participant: the loopback-only configuration
// (config/cyclonedds-loopback.xml, through omav::dds::use_loopback_config) and a domain id of
// its own, so two test processes running at once (ctest -j) do not hear each other.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <string>

#include "drivers/dds/dds_loopback.hpp"
#include "drivers/dds/dds_params.hpp"

namespace omav::test {

/// True when no process holds domain d's discovery port of participant index 0
/// (7400 + 250 d + 10, the DDSI default port mapping): probed by binding 127.0.0.1 to it.
inline bool domain_looks_free(std::uint32_t d) noexcept {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return true;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(7400u + 250u * d + 10u));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  close(fd);
  return ok;
}

/// A domain id in 100..199, starting from the process id and skipping domains in use (the
/// ports of domain d are 7400 + 250 d + ..., all below 65535 for d ≤ 232).
inline std::uint32_t test_domain_id() noexcept {
  const auto start = static_cast<std::uint32_t>(getpid());
  for (std::uint32_t k = 0; k < 100; ++k) {
    const std::uint32_t d = 100u + (start + k) % 100u;
    if (domain_looks_free(d)) return d;
  }
  return 100u + start % 100u;
}

/// use_loopback_config(extra), then DdsParams with the defaults but test_domain_id().
inline dds::DdsParams loopback_params(const std::string& extra = "") {
  dds::use_loopback_config(extra);
  dds::DdsParams p;
  p.domain_id = test_domain_id();
  return p;
}

}  // namespace omav::test
