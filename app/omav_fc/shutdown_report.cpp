#include "app/omav_fc/shutdown_report.hpp"

#include <sched.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "app/omav_fc/report.hpp"
#include "app/runtime/signals.hpp"
#include "app/telemetry/tracking_metrics.hpp"

namespace omav::fc {

namespace {
// Writes one output file; false (reported) if it could not be written completely.
template <typename Write>
bool write_output(const std::string& path, Write&& write) {
  try {
    write(path);
    return true;
  } catch (const std::exception& e) {
    std::cerr << "omav_fc: cannot write " << path << ": " << e.what() << "\n";
    return false;
  }
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("write failed");
}
}  // namespace

// ---- report: disarm, join, write every output (each write checked) -------------------------
int report(const Options& o, Flight& f, const RunResult& r, HealthCsv& health) {
  fc::FlightRuntime& rt = *f.rt;
  if (f.command_mode()) {
    f.link->set_accepting(false);  // commands still arriving: `unavailable`
    f.server->stop();              // joins the operator thread; removes the socket file
  }
  f.dds.stop_node();  // joins the DDS threads (a command in flight: `unavailable`)
  rt.stop(0.1);
  f.dds.stop_mocap();
  f.writer->stop();  // after the producer: every pushed row is drained
  const telemetry::LogWriterStats& ls = f.writer->stats();
  const double t_end = rt.now_s();
  const flight::FlightStatus& st = rt.status();
  std::printf("%s\n", fc::status_line(rt, st, t_end).c_str());

  nlohmann::json summary = fc::runtime_summary(rt, st, f.sim());
  summary["scenario"] = f.scenario.name;
  summary["controller"] = f.controller_name;
  summary["armed"] = r.armed;
  summary["flight_s"] = t_end - r.t_arm;
  summary["shutdown_signal"] = runtime::shutdown_signal();
  summary["memory_locked"] = f.process.memory_locked;
  summary["hal"] = o.hal;
  summary["arm"] = o.arm_auto ? "auto" : "operator";
  {
    nlohmann::json changes = nlohmann::json::array();
    for (const ModeChange& m : r.modes)
      changes.push_back({{"t_s", m.t_s}, {"from", flight::to_string(m.from)}, {"to", flight::to_string(m.to)},
                         {"cause", flight::to_string(m.cause)}});
    summary["flight_modes"]["changes_seen"] = changes;  // as the telemetry thread saw them (100 Hz)
    summary["flight_modes"]["changes_not_kept"] = r.modes_not_kept;
  }
  if (f.command_mode()) {
    const fc::OperatorLinkCounters& c = f.link->counters();
    runtime::HistogramSnapshot h;
    f.link->kill_to_zero().snapshot(h);
    const auto& sc = f.server->server().counters();
    summary["operator"] = {
        {"socket_path", f.ops_cfg.server.socket_path},
        {"trajectory_slots", f.slots->size()},
        {"requests", sc.requests.load()},
        {"submitted", c.submitted.load()},
        {"replied", c.replied.load()},
        {"withdrawn", c.withdrawn.load()},
        {"ring_full", c.ring_full.load()},
        {"not_running", c.not_running.load()},
        {"stale", c.stale.load()},
        {"reply_lost", c.reply_lost.load()},
        // kill: command queued → HAL write of all-zero rotor commands (allocation stage 2).
        {"kill_to_zero_us", {{"n", h.n}, {"max", h.max_us()}, {"p50", h.quantile_us(0.5)},
                             {"last", f.link->last_kill_to_zero_ns() >= 0
                                          ? static_cast<double>(f.link->last_kill_to_zero_ns()) * 1e-3 : -1.0},
                             // ... of which: queued until the release of the stage-2 tick that took it
                             // (≤ one period), and that tick's own delay (wake-up + compute)
                             {"last_queued", static_cast<double>(f.link->last_kill_queued_ns()) * 1e-3},
                             {"last_stage", static_cast<double>(f.link->last_kill_stage_ns()) * 1e-3}}},
        {"kills_not_zero", f.link->kills_not_zero()},
        {"allocation_period_us", 1e6 / f.rtp.allocation_rate_hz},
    };
  }
  if (!f.sim()) summary["can"] = f.can.summary(runtime::monotonic_ns());
  if (f.dds.active()) summary["dds"] = fc::dds_summary(f.dds, o.state_dds);
  summary["log"] = {{"ring_rows", f.log->capacity()},
                    {"ring_high_water", f.log->high_water()},
                    {"rows_pushed", f.log->pushed()},
                    {"rows_written", ls.rows_written},
                    {"rows_not_written", ls.rows_not_written},
                    {"write_errors", ls.write_errors},
                    {"metrics_errors", ls.metrics_errors},
                    {"error", ls.error},
                    {"writer_policy", f.writer->policy() == SCHED_OTHER ? "SCHED_OTHER" : "other"},
                    {"health_rows_not_written", health.rows_not_written}};

  bool ok = true;  // (the directory was created by activate())
  ok &= write_output(o.out_dir + "/runtime.json", [&](const std::string& p) { write_text(p, summary.dump(2) + "\n"); });
  if (!health.close()) {
    std::cerr << "omav_fc: cannot write " << health.path << ": " << health.error << " ("
              << health.rows_not_written << " rows not written)\n";
    ok = false;
  }
  if (ls.write_errors > 0 || ls.rows_not_written > 0) {
    std::cerr << "omav_fc: cannot write " << o.out_dir << "/log.csv: " << ls.error << " (" << ls.rows_not_written
              << " rows not written, " << ls.write_errors << " I/O errors)\n";
    ok = false;
  }
  if (f.log->dropped() > 0) std::cerr << "omav_fc: log.csv misses " << f.log->dropped() << " rows (ring full)\n";
  telemetry::RunMetrics met;
  met.scenario = f.scenario.name;
  met.controller = f.controller_name;
  met.disturbance = o.disturbance;
  bool metrics_ok = true;
  try {  // after disarm, not real-time: reads the error series back (tracking_accumulator.hpp)
    f.writer->metrics().finish(met);
  } catch (const std::exception& e) {
    std::cerr << "omav_fc: cannot compute " << o.out_dir << "/metrics.json: " << e.what() << "\n";
    metrics_ok = false;
    ok = false;
  }
  met.tilt_rate_limit_rad_s = f.vehicle.geometry.tilt_rate_limit_rad_s;
  runtime::LoopHealthSnapshot ns;
  runtime::snapshot(rt.nmpc.health, ns);
  met.compute_ms.p50 = ns.compute.quantile_us(0.5) * 1e-3;
  met.compute_ms.p99 = ns.compute.quantile_us(0.99) * 1e-3;
  met.compute_ms.max = ns.compute.max_us() * 1e-3;
  met.deadline_misses = rt.nmpc.health.overruns.load() + rt.alloc.health.overruns.load();
  met.state_samples_rejected = st.alloc.samples_withheld;
  met.nmpc_not_converged = st.control.counters.not_converged;
  met.nmpc_deadline_exits = st.control.counters.deadline_exits;
  if (metrics_ok)
    ok &= write_output(o.out_dir + "/metrics.json", [&](const std::string& p) { telemetry::write_metrics_json(met, p); });
  std::printf("%s", telemetry::format_table(met).c_str());
  if (!ok) {
    std::fprintf(stderr, "omav_fc: some outputs in %s were not written (see above)\n", o.out_dir.c_str());
    return 2;
  }
  std::printf("[omav_fc] wrote %s/{log.csv,metrics.json,health.csv,runtime.json}\n", o.out_dir.c_str());
  return r.armed ? 0 : 1;
}

}  // namespace omav::fc
