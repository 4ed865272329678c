#include "app/omav_fc/report.hpp"

#include <sched.h>

#include <algorithm>
#include <cstdio>
#include <memory>

namespace omav::fc {

namespace {
const ThreadInfo* threads_of(const FlightRuntime& rt, int i) {
  return i == 0 ? &rt.alloc : i == 1 ? &rt.nmpc : &rt.simt;
}
std::unique_ptr<runtime::LoopHealthSnapshot> snap(const ThreadInfo& ti) {
  auto s = std::make_unique<runtime::LoopHealthSnapshot>();
  runtime::snapshot(ti.health, *s);
  return s;
}
// Non-empty buckets as {floor_us: count} (tools/omav-jitter merges runs from these).
nlohmann::json buckets(const runtime::HistogramSnapshot& h) {
  nlohmann::json b = nlohmann::json::object();
  for (int i = 0; i < runtime::kHistBuckets; ++i)
    if (h.counts[static_cast<std::size_t>(i)] != 0)
      b[std::to_string(runtime::histogram_bucket_floor_us(i))] = h.counts[static_cast<std::size_t>(i)];
  return b;
}
// Wake-ups later than the spike threshold, in flight time (s since take-off).
nlohmann::json spikes(const runtime::LoopHealth& h, const hal::TimeBase& tb, double takeoff_s) {
  nlohmann::json a = nlohmann::json::array();
  const auto n = std::min<std::uint32_t>(h.spikes.load(), runtime::LoopHealth::kMaxSpikes);
  for (std::uint32_t k = 0; k < n; ++k)
    a.push_back({{"t_s", hal::ns_to_s(tb.runtime_from_monotonic(h.spike_release_ns[k].load())) - takeoff_s},
                 {"latency_ms", static_cast<double>(h.spike_latency_ns[k].load()) * 1e-6}});
  return a;
}
nlohmann::json quantiles(const runtime::HistogramSnapshot& h) {
  return {{"n", h.n},
          {"p50", h.quantile_us(0.5)},
          {"p99", h.quantile_us(0.99)},
          {"p999", h.quantile_us(0.999)},
          {"max", h.max_us()}};
}
}  // namespace

std::string status_line(const FlightRuntime& rt, const flight::FlightStatus& st, double t_s) {
  char buf[256];
  std::string s;
  std::snprintf(buf, sizeof buf, "[omav_fc] t=%6.1fs mode=%s src=%s", t_s,
                flight::to_string(st.alloc.mode), flight::to_string(st.alloc.source));
  s += buf;
  for (int i = 0; i < 3; ++i) {
    const ThreadInfo& ti = *threads_of(rt, i);
    if (ti.health.cycles.load() == 0) continue;
    const auto h = snap(ti);
    std::snprintf(buf, sizeof buf,
                  " | %s cyc=%llu ovr=%llu lat p50/p99/max=%.0f/%.0f/%.0fus cmp p50/p99=%.0f/%.0fus",
                  ti.health.name, static_cast<unsigned long long>(h->cycles),
                  static_cast<unsigned long long>(h->overruns), h->wake_latency.quantile_us(0.5),
                  h->wake_latency.quantile_us(0.99), h->wake_latency.max_us(),
                  h->compute.quantile_us(0.5), h->compute.quantile_us(0.99));
    s += buf;
  }
  std::snprintf(buf, sizeof buf, " | state new=%llu withheld=%llu ekf acc/rej/late/resync=%llu/%llu/%llu/%llu",
                static_cast<unsigned long long>(st.alloc.samples_new),
                static_cast<unsigned long long>(st.alloc.samples_withheld),
                static_cast<unsigned long long>(st.alloc.observer.accepted),
                static_cast<unsigned long long>(st.alloc.observer.rejected),
                static_cast<unsigned long long>(st.alloc.observer.late),
                static_cast<unsigned long long>(st.alloc.observer.resyncs));
  s += buf;
  std::snprintf(buf, sizeof buf, " | rt_heap=%llu rt_locks=%llu",
                static_cast<unsigned long long>(rt.alloc.slot.allocations.load() +
                                                rt.nmpc.slot.allocations.load() +
                                                rt.simt.slot.allocations.load()),
                static_cast<unsigned long long>(rt.alloc.slot.lock_calls.load() +
                                                rt.nmpc.slot.lock_calls.load() +
                                                rt.simt.slot.lock_calls.load()));
  s += buf;
  return s;
}

std::string health_csv_header() {
  std::string h = "t_s,mode,source";
  for (const char* n : {"alloc", "nmpc", "sim"})
    for (const char* f : {"cycles", "overruns", "missed", "lat_p50_us", "lat_p99_us", "lat_max_us",
                          "cmp_p50_us", "cmp_p99_us", "cmp_max_us", "heap", "locks"})
      h += std::string(",") + n + "_" + f;
  h += ",samples_new,samples_withheld,ekf_accepted,ekf_rejected,ekf_late,ekf_resyncs";
  h += ",withheld_invalid,withheld_stale,withheld_future,withheld_gate,reason,nmpc_bad_streak,control_refused,nmpc_not_converged,nmpc_deadline_exits";
  h += ",flight_mode,mode_cause,prearm_failures,commands_accepted,commands_refused";
  return h;
}

std::string health_csv_row(const FlightRuntime& rt, const flight::FlightStatus& st, double t_s) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.3f,%s,%s", t_s,
                flight::to_string(st.alloc.mode), flight::to_string(st.alloc.source));
  std::string row = buf;
  for (int i = 0; i < 3; ++i) {
    const ThreadInfo& ti = *threads_of(rt, i);
    const auto h = snap(ti);
    std::snprintf(buf, sizeof buf, ",%llu,%llu,%llu,%.0f,%.0f,%.1f,%.0f,%.0f,%.1f,%llu,%llu",
                  static_cast<unsigned long long>(h->cycles), static_cast<unsigned long long>(h->overruns),
                  static_cast<unsigned long long>(h->missed_periods), h->wake_latency.quantile_us(0.5),
                  h->wake_latency.quantile_us(0.99), h->wake_latency.max_us(), h->compute.quantile_us(0.5),
                  h->compute.quantile_us(0.99), h->compute.max_us(),
                  static_cast<unsigned long long>(ti.slot.allocations.load()),
                  static_cast<unsigned long long>(ti.slot.lock_calls.load()));
    row += buf;
  }
  std::snprintf(buf, sizeof buf, ",%llu,%llu,%llu,%llu,%llu,%llu", static_cast<unsigned long long>(st.alloc.samples_new),
                static_cast<unsigned long long>(st.alloc.samples_withheld),
                static_cast<unsigned long long>(st.alloc.observer.accepted),
                static_cast<unsigned long long>(st.alloc.observer.rejected),
                static_cast<unsigned long long>(st.alloc.observer.late),
                static_cast<unsigned long long>(st.alloc.observer.resyncs));
  row += buf;
  std::snprintf(buf, sizeof buf, ",%llu,%llu,%llu,%llu,%s,%d,%llu,%llu,%llu",
                static_cast<unsigned long long>(st.alloc.withheld_invalid),
                static_cast<unsigned long long>(st.alloc.withheld_stale),
                static_cast<unsigned long long>(st.alloc.withheld_future),
                static_cast<unsigned long long>(st.alloc.withheld_gate), flight::to_string(st.alloc.reason),
                st.alloc.nmpc_bad_streak, static_cast<unsigned long long>(st.control.refused_inputs),
                static_cast<unsigned long long>(st.control.counters.not_converged),
                static_cast<unsigned long long>(st.control.counters.deadline_exits));
  row += buf;
  std::snprintf(buf, sizeof buf, ",%s,%s,0x%x,%llu,%llu", flight::to_string(st.alloc.flight_mode),
                flight::to_string(st.alloc.mode_cause), static_cast<unsigned>(st.alloc.prearm_failures),
                static_cast<unsigned long long>(st.alloc.commands_accepted),
                static_cast<unsigned long long>(st.alloc.commands_refused));
  row += buf;
  return row;
}

nlohmann::json runtime_summary(const FlightRuntime& rt, const flight::FlightStatus& st, bool sim) {
  nlohmann::json j;
  const flight::AllocationStatus& a = st.alloc;
  const double takeoff_s = a.flight > 0 ? hal::ns_to_s(a.takeoff_ns) : -1.0;  // runtime time
  j["hal"] = sim ? "sim" : "none";
  nlohmann::json th = nlohmann::json::object();
  for (int i = 0; i < 3; ++i) {
    const ThreadInfo& ti = *threads_of(rt, i);
    if (i == 2 && !sim) continue;
    const auto h = snap(ti);
    const auto& r = ti.rt_report;
    th[ti.health.name] = {
        {"period_us", static_cast<double>(ti.health.period_ns) * 1e-3},
        {"policy", r.fifo_active ? "SCHED_FIFO" : "SCHED_OTHER"},
        {"priority", r.priority},
        {"cpu", r.cpu},
        {"affinity_ok", r.affinity_ok},
        {"stack_prefaulted_bytes", r.stack_prefaulted_bytes},
        {"warning", r.warning},
        {"cycles", h->cycles},
        {"overruns", h->overruns},
        {"missed_periods", h->missed_periods},
        {"wake_latency_us", quantiles(h->wake_latency)},
        {"wake_latency_at_or_above_period", h->wake_latency.count_at_or_above_us(ti.health.period_ns / 1000)},
        {"compute_us", quantiles(h->compute)},
        {"wake_latency_hist_us", buckets(h->wake_latency)},
        {"latency_spikes", spikes(ti.health, rt.time_base(), takeoff_s)},
        {"heap_allocations_after_arm", ti.slot.allocations.load()},
        {"lock_acquisitions_after_arm", ti.slot.lock_calls.load()},
    };
  }
  j["threads"] = th;
  {
    // Sample stamp → HAL write of the first command from a plan made from that sample.
    runtime::HistogramSnapshot h;
    rt.sample_to_actuation.snapshot(h);
    j["sample_to_actuation_us"] = quantiles(h);
    runtime::HistogramSnapshot hx;
    rt.sample_to_x0.snapshot(hx);
    j["sample_to_x0_us"] = quantiles(hx);
  }
  j["monitor"] = {{"hooks_installed", runtime::rt_monitor::hooks_installed()},
                  {"allocations_after_arm_all_threads", runtime::rt_monitor::allocations_since_arm()},
                  {"locks_after_arm_all_threads", runtime::rt_monitor::locks_since_arm()}};
  j["failsafe"] = {
      {"final_mode", flight::to_string(a.mode)},
      {"reason", flight::to_string(a.reason)},
      {"transitions", a.transitions},
      {"recoveries", a.recoveries},
      {"rejected_commands", a.rejected_commands},
      {"takeoff_s", takeoff_s},
      {"nmpc_ticks", a.nmpc_ticks},
      {"pd_ticks", a.pd_ticks},
      {"hover_hold_ticks", a.hold_ticks},
      {"idle_ticks", a.idle_ticks},
      {"zero_ticks", a.zero_ticks},
      {"blocked_nonfinite_commands", a.blocked_commands},
      {"nonfinite_commands_to_hal", a.nan_commands_to_hal},
      {"output_errors", a.output_errors},
      {"last_tracking_t_s", a.last_nmpc_ns >= 0 ? hal::ns_to_s(a.last_nmpc_ns) : -1.0},
  };
  // The flight modes (app/flight/mode_machine.hpp) at the end of the run.
  j["flight_modes"] = {{"final_mode", flight::to_string(a.flight_mode)},
                       {"final_cause", flight::to_string(a.mode_cause)},
                       {"mode_changes", a.mode_changes},
                       {"flights", a.flight},
                       {"commands_accepted", a.commands_accepted},
                       {"commands_refused", a.commands_refused},
                       {"prearm_failures", a.prearm_failures}};
  // State samples through the allocation thread's observer gate (what reaches the NMPC).
  j["state_input"] = {{"samples_new", a.samples_new},
                      {"withheld", a.samples_withheld},
                      {"withheld_invalid", a.withheld_invalid},
                      {"withheld_stale", a.withheld_stale},
                      {"withheld_future", a.withheld_future},
                      {"withheld_gate", a.withheld_gate},
                      {"observer_accepted", st.alloc.observer.accepted},
                      {"observer_rejected", st.alloc.observer.rejected},
                      {"observer_late", st.alloc.observer.late},
                      {"observer_resyncs", st.alloc.observer.resyncs}};
  const auto& cc = st.control.counters;
  j["control_task"] = {{"ticks", cc.ticks}, {"no_state", cc.no_state}, {"stale_state", cc.stale_state},
                       {"invalid_state", cc.invalid_state}, {"controller_errors", cc.controller_errors},
                       {"not_converged", cc.not_converged}, {"deadline_exits", cc.deadline_exits},
                       {"unusable_outputs", cc.unusable_outputs}, {"refused_inputs", st.control.refused_inputs},
                       {"missed", st.control.missed}, {"overruns", st.control.overruns}};
  const auto& ac = a.allocation;
  j["allocation_task"] = {{"ticks", ac.ticks}, {"saturated", ac.saturated}, {"rejected", ac.rejected},
                          {"output_errors", ac.output_errors}};
  j["log_dropped"] = rt.log_dropped();
  const hal::ActuatorCommand& last = rt.last_sent();
  double max_w = 0.0;
  for (int k = 0; k < last.n_rotors; ++k)
    max_w = std::max(max_w, last.rotor_speed_rad_s[static_cast<std::size_t>(k)]);
  j["last_command"] = {{"armed", last.armed}, {"max_rotor_speed_rad_s", max_w}, {"n_rotors", last.n_rotors}};
  return j;
}

}  // namespace omav::fc
