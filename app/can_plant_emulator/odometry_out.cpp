#include "app/can_plant_emulator/odometry_out.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#ifdef OMAV_HAVE_DDS
#include "drivers/dds/dds_loopback.hpp"
#include "drivers/dds/odometry_conversion.hpp"
#include "drivers/dds/participant.hpp"
#endif

namespace omav::emu {

#ifdef OMAV_HAVE_DDS
struct OdometryOut::Impl {
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::Writer> writer;
  std::array<char, 64> frame{}, child{};
  nav_msgs_msg_dds__Odometry_ msg{};
};

OdometryOut::OdometryOut() = default;
OdometryOut::~OdometryOut() {
  if (impl_) impl_->writer.reset();  // endpoints before their participant
}

void OdometryOut::open(const config::DdsConfig& cfg) {
  if (std::getenv("CYCLONEDDS_URI") == nullptr) dds::use_loopback_config();
  impl_ = std::make_unique<Impl>();
  dds::DdsParams p;
  p.domain_id = cfg.domain_id;
  p.ns = cfg.ns;
  impl_->participant = std::make_unique<dds::Participant>(p);
  impl_->writer = std::make_unique<dds::Writer>(*impl_->participant, dds::kOdometryTopic);
  std::snprintf(impl_->frame.data(), impl_->frame.size(), "%s", cfg.world_frame_id.c_str());
  std::snprintf(impl_->child.data(), impl_->child.size(), "%s", cfg.body_frame_id.c_str());
}

bool OdometryOut::publish(const RigidBodyState& x, std::int64_t stamp_ns) noexcept {
  if (!impl_) return false;
  dds::odometry_from_state(x, stamp_ns, impl_->frame.data(), impl_->child.data(), impl_->msg);
  if (impl_->writer->write(&impl_->msg)) {
    ++published_;
    return true;
  }
  ++errors_;
  return false;
}

std::uint32_t OdometryOut::matched() const noexcept { return impl_ ? impl_->writer->matched() : 0; }
#else
struct OdometryOut::Impl {};
OdometryOut::OdometryOut() = default;
OdometryOut::~OdometryOut() = default;
void OdometryOut::open(const config::DdsConfig&) {
  throw std::runtime_error("--state-out dds: this can_plant_emulator was built without Cyclone DDS (-DOMAV_DDS=OFF)");
}
bool OdometryOut::publish(const RigidBodyState&, std::int64_t) noexcept { return false; }
std::uint32_t OdometryOut::matched() const noexcept { return 0; }
#endif

}  // namespace omav::emu
