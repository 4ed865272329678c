#include "app/compose/controller_factory.hpp"

#include <functional>
#include <stdexcept>
#include <utility>

#include "app/config/ekf_config.hpp"
#include "app/config/nmpc_config.hpp"
#include "app/config/pd_config.hpp"
#include "app/runtime/thread_cpu_clock.hpp"
#include "core/control/pd_controller.hpp"
#include "core/estimation/ekf_observer.hpp"
#include "core/nmpc/nmpc_controller.hpp"

namespace omav::flight {

namespace {

using Builder = std::function<ControllerStack(const ControllerContext&)>;
struct Entry {
  const char* name;
  Builder build;
};

ControllerStack build_pd(const ControllerContext& ctx) {
  ControllerStack s;
  s.name = "pd";
  s.controller = std::make_unique<PdController>(ctx.vehicle.body, config::parse_pd(ctx.root),
                                                ctx.vehicle.limits);
  return s;
}

// The paper's NMPC (issue 3): `nmpc:` section, model and wrench limits from `vehicle:`.
// Its feedback deadline (nmpc.qp_feedback_budget_us, issue 14) reads the CPU clock of the
// thread that runs compute(): the NMPC thread in omav_fc, the simulation loop in omav_sim.
ControllerStack build_nmpc(const ControllerContext& ctx) {
  ControllerStack s;
  s.name = "nmpc";
  nmpc::NmpcParams p = config::parse_nmpc(ctx.root, ctx.vehicle.limits);
  if (p.wrench_constraints == nmpc::WrenchConstraints::kEnvelope)
    p.envelope = nmpc::make_wrench_envelope(ctx.vehicle.geometry, p.envelope.options);
  std::unique_ptr<nmpc::NmpcController> c = nmpc::NmpcController::create(p, ctx.vehicle.body);
  if (!c) throw std::runtime_error("nmpc: terminal weight (CARE at hover) could not be computed");
  if (ctx.nmpc_cpu_deadline) c->set_clock(&runtime::thread_cpu_us, nullptr);
  s.controller = std::move(c);
  return s;
}

// NMPC + disturbance EKF (issue 4): the EKF's Δf̂_W, Δτ̂_B are the NMPC's disturbance
// parameters (eq. 11); `ekf:` section, the controller's model from `vehicle:`.
ControllerStack build_nmpc_ekf(const ControllerContext& ctx) {
  ControllerStack s = build_nmpc(ctx);
  s.name = "nmpc-ekf";
  s.observer = std::make_unique<EkfObserver>(ctx.vehicle.body, config::parse_ekf(ctx.root));
  return s;
}

// The registry, best controller first. Controllers from other folders register here.
const std::vector<Entry>& registry() {
  static const std::vector<Entry> entries = {
      {"nmpc-ekf", build_nmpc_ekf},
      {"nmpc", build_nmpc},
      {"pd", build_pd},
  };
  return entries;
}

}  // namespace

std::vector<std::string> controller_names() {
  std::vector<std::string> n;
  for (const auto& e : registry()) n.emplace_back(e.name);
  return n;
}

std::string default_controller_name() { return registry().front().name; }

ControllerStack make_controller(const std::string& name, const ControllerContext& ctx) {
  for (const auto& e : registry())
    if (name == e.name) return e.build(ctx);
  std::string list;
  for (const auto& n : controller_names()) list += (list.empty() ? "" : "|") + n;
  throw std::invalid_argument("unknown controller '" + name + "' (expected " + list + ")");
}

}  // namespace omav::flight
