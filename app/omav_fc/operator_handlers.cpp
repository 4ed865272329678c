#include "app/omav_fc/operator_handlers.hpp"

#include <cstdio>
#include <mutex>

namespace omav::fc {

namespace {
template <std::size_t N>
void copy_name(char (&dst)[N], const char* src) {
  std::snprintf(dst, N, "%s", src);
}
}  // namespace

// ---- operator handlers (the operator server's thread: SCHED_OTHER, may allocate) -----------
// A command: `track FILE` is loaded and validated here into a free slot; then the command goes
// through the link to the allocation thread, whose reply comes back (or `unavailable`).
flight::CommandReply command_handler(Flight& f, const flight::OperatorCommand& c) {
  std::lock_guard<std::mutex> serial(f.submit_mu);
  flight::OperatorCommand cmd = c;
  if (cmd.verb == flight::OperatorVerb::kTrack) {
    const fc::TrajectorySlotTable::Loaded ld = f.slots->load(cmd.track_file, f.rt->slots_in_use(), f.last_track_slot);
    if (ld.slot < 0) {
      std::fprintf(stderr, "[omav_fc] track %s refused: %s\n", cmd.track_file, ld.error.c_str());
      flight::CommandReply r;
      r.refusal = flight::CommandRefusal::kBadArgument;
      std::snprintf(r.detail, sizeof r.detail, "%s", ld.error.c_str());  // the file's own text (cut to fit)
      return r;
    }
    cmd.track_slot = ld.slot;
    f.last_track_slot = ld.slot;
  }
  return f.link->submit(cmd);
}

// A trajectory from command/trajectory (the DDS command thread): into a free slot, then track.
flight::CommandReply track_samples_handler(Flight& f, const std::string& name, const TrajectorySample* samples,
                                           std::size_t n, SampleColumns columns, std::int64_t t0_ns) {
  if (!f.command_mode()) throw fc::OperatorUnavailable("no operator commands with --arm auto");
  std::lock_guard<std::mutex> serial(f.submit_mu);
  const fc::TrajectorySlotTable::Loaded ld =
      f.slots->load_samples(name, samples, n, columns, f.rt->slots_in_use(), f.last_track_slot);
  flight::CommandReply r;
  if (ld.slot < 0) {
    r.refusal = flight::CommandRefusal::kBadArgument;
    std::snprintf(r.detail, sizeof r.detail, "%s", ld.error.c_str());
    return r;
  }
  flight::OperatorCommand cmd;
  cmd.verb = flight::OperatorVerb::kTrack;
  cmd.id = 0x7fffff00u + static_cast<std::uint32_t>(ld.slot);
  std::snprintf(cmd.track_file, sizeof cmd.track_file, "%s", name.c_str());
  cmd.track_slot = ld.slot;
  cmd.track_t0_ns = t0_ns;
  f.last_track_slot = ld.slot;
  return f.link->submit(cmd);
}

ops::StatusSnapshot status_snapshot(Flight& f) {
  ops::StatusSnapshot s;
  std::int32_t slot = -1;
  {
    std::lock_guard<std::mutex> g(f.board.mu);
    s = f.board.snap;
    slot = f.board.track_slot;
  }
  if (slot >= 0 && f.slots) std::snprintf(s.track_file, sizeof s.track_file, "%s", f.slots->file(slot).c_str());
  return s;
}

std::string status_handler(Flight& f) { return ops::status_text(status_snapshot(f)); }

// The telemetry thread's snapshot of the flight for `status`.
void publish_status(Flight& f, const flight::FlightStatus& st, double t_s) {
  const flight::AllocationStatus& a = st.alloc;
  const fc::OpsView& v = f.rt->ops_view();
  ops::StatusSnapshot s;
  s.t_s = t_s;
  copy_name(s.mode, flight::to_string(a.flight_mode));
  s.armed = a.mode != flight::FlightMode::kDisarmed;
  s.state_valid = v.has_state && (a.prearm_failures & flight::kPrearmNoState) == 0;
  if (v.has_state) {
    s.state_age_s = hal::ns_to_s(hal::saturating_sub(v.now_ns, v.stamp_ns));
    s.p_W_m = v.p_W_m;
    s.q_WB = v.q_WB;
  }
  s.p_ref_W_m = v.p_ref_W_m;
  copy_name(s.controller, flight::to_string(a.source));
  copy_name(s.failsafe, a.mode == flight::FlightMode::kFailsafe ? flight::to_string(a.reason) : "none");
  s.prearm_failures = a.prearm_failures;
  s.commands_accepted = a.commands_accepted;
  s.commands_refused = a.commands_refused;
  std::lock_guard<std::mutex> g(f.board.mu);
  f.board.snap = s;
  f.board.track_slot = a.flight_mode == flight::Mode::kTrack ? v.ref_slot : -1;
}

}  // namespace omav::fc
