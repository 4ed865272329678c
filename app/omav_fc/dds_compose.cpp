#include "app/omav_fc/dds_compose.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "app/config/dds_config.hpp"
#include "app/omav_fc/flight_runtime.hpp"
#include "app/runtime/cpu_affinity.hpp"
#ifdef OMAV_HAVE_DDS
#include "app/omav_fc/dds_mocap.hpp"
#include "drivers/dds/participant.hpp"
#endif

namespace omav::fc {

#ifdef OMAV_HAVE_DDS
struct DdsParts::Impl {
  std::unique_ptr<DdsNode> node;
  std::unique_ptr<DdsMocap> mocap;  // --hal sim --state dds
};
#else
struct DdsParts::Impl {};
#endif

DdsParts::DdsParts() = default;
DdsParts::~DdsParts() {
  stop_node();
  stop_mocap();
}

#ifdef OMAV_HAVE_DDS
hal::StateInput* DdsParts::state_input() noexcept { return impl ? impl->node->state_input() : nullptr; }
void DdsParts::stop_node() {
  if (impl && impl->node) impl->node->stop();
}
void DdsParts::stop_mocap() {
  if (impl && impl->mocap) impl->mocap->stop();
}

bool compose_dds(const config::YamlNode& root, bool state_dds, hal::StateInput* world_samples,
                 std::int64_t world_period_ns, const faults::FaultPlan& faults, bool no_rt, DdsHooksFor hooks,
                 DdsParts& out, std::string* err) {
  config::DdsConfig cfg = config::parse_dds(root);
  if (no_rt) cfg.fifo_priority = 0;
  if (!cfg.enabled && !state_dds) return true;
  // Built aside and handed over whole: a participant Cyclone refuses (e.g. a CYCLONEDDS_URI
  // it cannot parse) is an error message and exit 2, never a half-built node.
  auto impl = std::make_unique<DdsParts::Impl>();
  try {
    // Cyclone starts its threads (receive, delivery, timed events, gc, lease) with the first
    // participant: made under dds.cpu they inherit it (docs/config.md dds.cpu).
    const runtime::ScopedThreadCpu on_dds_cpu(cfg.cpu);
    if (on_dds_cpu.error() != 0)
      std::fprintf(stderr, "omav_fc: dds: warning: CPU affinity to cpu %d refused (%s); Cyclone's threads run on any CPU\n",
                   cfg.cpu, std::strerror(on_dds_cpu.error()));
    impl->node = std::make_unique<DdsNode>(cfg, state_dds, std::move(hooks));
    if (state_dds && world_samples != nullptr)
      impl->mocap = std::make_unique<DdsMocap>(cfg, *world_samples, world_period_ns, faults.odometry_vanish_at_s);
  } catch (const dds::DdsError& e) {
    if (err != nullptr) {
      const char* uri = std::getenv("CYCLONEDDS_URI");
      *err = std::string("dds: cannot start the DDS node: ") + e.what() +
             " (CYCLONEDDS_URI=" + (uri != nullptr ? uri : "unset") + "; Cyclone's own message above names the bad element)";
    }
    return false;
  }
  out.impl = std::move(impl);
  return true;
}

void start_dds(DdsParts& parts, const FlightRuntime& rt) {
  if (!parts.impl) return;
  parts.impl->node->bind(rt.time_base());
  parts.impl->node->start();
  if (parts.impl->mocap) parts.impl->mocap->start(rt.time_base(), rt.takeoff_ns());
}

nlohmann::json dds_summary(const DdsParts& parts, bool state_dds) {
  if (!parts.impl) return nullptr;
  nlohmann::json j = parts.impl->node->summary();
  j["state_input"] = state_dds ? "dds" : "hal";
  if (parts.impl->mocap)
    j["mocap"] = {{"published", parts.impl->mocap->published()}, {"vanished", parts.impl->mocap->vanished()},
                  {"pin_refused", parts.impl->mocap->pin_refused()}};
  return j;
}
#else
hal::StateInput* DdsParts::state_input() noexcept { return nullptr; }
void DdsParts::stop_node() {}
void DdsParts::stop_mocap() {}

bool compose_dds(const config::YamlNode& root, bool state_dds, hal::StateInput*, std::int64_t,
                 const faults::FaultPlan&, bool, DdsHooksFor, DdsParts&, std::string* err) {
  const config::DdsConfig cfg = config::parse_dds(root);  // still checked: the same file works everywhere
  if (!cfg.enabled && !state_dds) return true;
  *err = "dds: this omav_fc was built without Cyclone DDS (-DOMAV_DDS=OFF): set dds.enabled false and drop --state dds";
  return false;
}
void start_dds(DdsParts&, const FlightRuntime&) {}
nlohmann::json dds_summary(const DdsParts&, bool) { return nullptr; }
#endif

}  // namespace omav::fc
