#include "drivers/dds/dds_loopback.hpp"

#include <stdlib.h>  // setenv
#include <unistd.h>  // access

#include <stdexcept>

namespace omav::dds {

const char* loopback_config_path() noexcept { return OMAV_DDS_LOOPBACK_XML; }

std::string loopback_uri(const std::string& extra) {
  std::string uri = std::string("file://") + loopback_config_path();
  if (!extra.empty()) uri += "," + extra;
  return uri;
}

void use_loopback_config(const std::string& extra) {
  if (access(loopback_config_path(), R_OK) != 0)
    throw std::runtime_error(std::string(loopback_config_path()) +
                             ": the loopback Cyclone DDS configuration is missing");
  if (setenv("CYCLONEDDS_URI", loopback_uri(extra).c_str(), 1) != 0)
    throw std::runtime_error("setenv(CYCLONEDDS_URI) failed");
}

}  // namespace omav::dds
