#include "app/config/runtime_config.hpp"

#include <cmath>

namespace omav::config {

namespace {
runtime::ThreadRtParams parse_thread(const YamlNode& threads, const std::string& name) {
  const YamlNode t = threads.child(name);
  runtime::ThreadRtParams p;
  p.fifo = t.boolean("fifo");
  p.priority = t.integer("priority", 1, 99);
  p.cpu = t.integer("cpu", -1, 1023);
  p.prefault_stack_bytes = static_cast<std::size_t>(t.integer("prefault_stack_kib", 0, 8192)) * 1024u;
  p.phase_ns = static_cast<std::int64_t>(t.integer("phase_us", 0, 1000000)) * 1000;
  return p;
}
}  // namespace

runtime::RuntimeParams parse_runtime(const YamlNode& root) {
  const YamlNode r = root.child("runtime");
  runtime::RuntimeParams p;
  p.nmpc_rate_hz = r.in_range("nmpc_rate_hz", 1.0, 1000.0);
  p.allocation_rate_hz = r.in_range("allocation_rate_hz", 1.0, 10000.0);
  p.sim_rate_hz = r.in_range("sim_rate_hz", 1.0, 100000.0);
  p.status_rate_hz = r.in_range("status_rate_hz", 0.01, 100.0);
  p.lock_memory = r.boolean("lock_memory");

  // The allocation thread evaluates the NMPC trajectory at its own ticks: it must run at an
  // integer multiple of the NMPC rate, and the plant must step at least as often.
  const double ratio = p.allocation_rate_hz / p.nmpc_rate_hz;
  if (ratio < 1.0 || std::fabs(ratio - std::round(ratio)) > 1e-9)
    r.fail("allocation_rate_hz", "an integer multiple (>= 1) of nmpc_rate_hz (" +
                                     std::to_string(p.nmpc_rate_hz) + ")");
  if (p.sim_rate_hz < p.allocation_rate_hz)
    r.fail("sim_rate_hz", "at least allocation_rate_hz (" + std::to_string(p.allocation_rate_hz) + ")");

  const YamlNode threads = r.child("threads");
  p.nmpc = parse_thread(threads, "nmpc");
  p.allocation = parse_thread(threads, "allocation");
  {
    // Optional second stage of the allocation thread: the HAL write after the NMPC's feedback.
    const YamlNode a = threads.child("allocation");
    if (a.has("output_phase_us")) {
      p.allocation.output_phase_ns = static_cast<std::int64_t>(a.integer("output_phase_us", 0, 1000000)) * 1000;
      const double period_us = 1e6 / p.allocation_rate_hz;
      if (p.allocation.output_phase_ns <= p.allocation.phase_ns ||
          static_cast<double>(p.allocation.output_phase_ns) * 1e-3 >= period_us)
        a.fail("output_phase_us", "greater than phase_us (" + std::to_string(p.allocation.phase_ns / 1000) +
                                      ") and less than the allocation period (" + std::to_string(period_us) + " us)");
    }
  }
  p.sim = parse_thread(threads, "sim");
  const double periods_s[3] = {1.0 / p.nmpc_rate_hz, 1.0 / p.allocation_rate_hz, 1.0 / p.sim_rate_hz};
  const char* names[3] = {"nmpc", "allocation", "sim"};
  const runtime::ThreadRtParams* ts[3] = {&p.nmpc, &p.allocation, &p.sim};
  for (int i = 0; i < 3; ++i)
    if (static_cast<double>(ts[i]->phase_ns) * 1e-9 >= periods_s[i])
      threads.child(names[i]).fail("phase_us", "less than the thread's period (" +
                                                   std::to_string(periods_s[i] * 1e6) + " us)");

  const YamlNode f = r.child("failsafe");
  p.failsafe.stale_state_periods = f.integer("stale_state_periods", 1, 100);
  p.failsafe.nmpc_bad_cycles = f.integer("nmpc_bad_cycles", 0, 1000);
  p.failsafe.actuator_error_cycles = f.integer("actuator_error_cycles", 1, 100000);
  p.failsafe.actuator_disarm_cycles = f.integer("actuator_disarm_cycles", 1, 1000000);
  if (p.failsafe.actuator_disarm_cycles < p.failsafe.actuator_error_cycles)
    f.fail("actuator_disarm_cycles", "at least actuator_error_cycles (" +
                                         std::to_string(p.failsafe.actuator_error_cycles) + ")");
  p.failsafe.hold_timeout_s = f.in_range("hold_timeout_s", 0.0, 60.0);
  p.failsafe.recovery_cycles = f.integer("recovery_cycles", 0, 1000000);
  return p;
}

KeyField runtime_keys() {
  using namespace keys;
  const KeySchema thread = mapping({value("fifo"), value("priority"), value("cpu"),
                                    value("prefault_stack_kib"), value("phase_us")});
  const KeySchema allocation = mapping({value("fifo"), value("priority"), value("cpu"), value("prefault_stack_kib"),
                                        value("phase_us"), value("output_phase_us")});
  return key("runtime",
             mapping({value("nmpc_rate_hz"), value("allocation_rate_hz"), value("sim_rate_hz"),
                      value("status_rate_hz"), value("lock_memory"),
                      key("threads", mapping({key("nmpc", thread), key("allocation", allocation), key("sim", thread)})),
                      key("failsafe", mapping({value("stale_state_periods"), value("nmpc_bad_cycles"),
                                               value("actuator_error_cycles"), value("actuator_disarm_cycles"),
                                               value("hold_timeout_s"), value("recovery_cycles")}))}));
}

}  // namespace omav::config
