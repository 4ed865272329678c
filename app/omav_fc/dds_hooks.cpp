#include "app/omav_fc/dds_hooks.hpp"

#include <iostream>
#include <string>
#include <utility>

#include "app/omav_fc/operator_handlers.hpp"

namespace omav::fc {

int compose_flight_dds(const Options& o, const config::YamlNode& root, Flight& f, FlightSetup& setup) {
  fc::DdsHooksFor h;
  h.command = [&f](const flight::OperatorCommand& c) {
    if (!f.command_mode()) throw fc::OperatorUnavailable("no operator commands with --arm auto");
    return command_handler(f, c);
  };
  h.track = [&f](const std::string& name, const TrajectorySample* p, std::size_t n, SampleColumns c,
                 std::int64_t t0) { return track_samples_handler(f, name, p, n, c, t0); };
  h.status = [&f] { return status_snapshot(f); };
  h.output_view = [&f](fc::OutputView& v) { return f.rt->read_output_view(v); };
  h.horizon = [&f](fc::HorizonView& v) { return f.rt->read_horizon(v); };
  std::string err;
  if (!fc::compose_dds(root, o.state_dds, f.world ? &f.world->state_input() : nullptr,
                       f.world ? f.world->state_period_ns() : 0, o.faults, o.no_rt, std::move(h),
                       f.dds, &err)) {
    std::cerr << "omav_fc: " << err << "\n";
    return 2;
  }
  if (o.state_dds) setup.state_input = f.dds.state_input();
  // predicted_path: the NMPC's horizon (another controller has none to show).
  if (f.dds.active()) setup.horizon_source = dynamic_cast<const nmpc::NmpcController*>(f.stack.controller.get());
  return 0;
}

}  // namespace omav::fc
