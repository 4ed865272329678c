#include "app/flight/mode_machine.hpp"

#include <cmath>
#include <limits>

#include "app/flight/detail_text.hpp"
#include "hal/time_base.hpp"

namespace omav::flight {

const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::kDisarmed: return "disarmed";
    case Mode::kArmed: return "armed";
    case Mode::kTakeoff: return "takeoff";
    case Mode::kHold: return "hold";
    case Mode::kGoto: return "goto";
    case Mode::kTrack: return "track";
    case Mode::kLand: return "land";
  }
  return "unknown";
}

const char* to_string(ModeCause c) noexcept {
  switch (c) {
    case ModeCause::kNone: return "none";
    case ModeCause::kTouchdown: return "touchdown";
    case ModeCause::kNmpcFailsafe: return "nmpc_failsafe";
    case ModeCause::kOutputFailsafe: return "output_failsafe";
    case ModeCause::kActuatorFailsafe: return "actuator_failsafe";
    case ModeCause::kStateDegraded: return "state_degraded";
    case ModeCause::kReferenceInvalid: return "reference_invalid";
    case ModeCause::kSupervisorDisarm: return "supervisor_disarm";
    case ModeCause::kKill: return "kill";
    case ModeCause::kPlanFailed: return "plan_failed";
  }
  return "unknown";
}

void prearm_names(std::uint32_t bits, char* out, std::size_t size) noexcept {
  static constexpr struct {
    std::uint32_t bit;
    const char* name;
  } kNames[] = {
      {kPrearmNoState, "no_state"},         {kPrearmStateStream, "state_stream"},
      {kPrearmActuators, "actuators"},      {kPrearmReference, "reference"},
      {kPrearmNotAtRest, "not_at_rest"},    {kPrearmSupervisor, "shutting_down"},
  };
  DetailText t(out, size);
  bool first = true;
  for (const auto& n : kNames) {
    if ((bits & n.bit) == 0) continue;
    if (!first) t.add(",");
    t.add(n.name);
    first = false;
  }
}

namespace {
// "needs force_B_N z 45.20 beyond 40.00 at t=3.10 s".
void describe_plan(const ReferencePlan& p, DetailText& t) noexcept {
  if (p.status == PlanStatus::kBadInput) {
    t.add("the reference in use or the target is not finite / not a unit quaternion");
    return;
  }
  static constexpr const char* kAxis[] = {"x", "y", "z"};
  const BoundUse& w = p.worst;
  t.add("no plan inside the NMPC bounds (x margin) up to ").add(p.duration_s, 1).add(" s: needs ");
  t.add(bound_kind_name(w.kind)).add(" ").add(kAxis[w.axis >= 0 && w.axis < 3 ? w.axis : 0]).add(" ");
  t.add(w.value, 2).add(" beyond ").add(w.limit, 2).add(" at t=").add(w.t_s, 2).add(" s");
}

ReferencePoint at_rest(const RigidBodyState& x) noexcept {
  ReferencePoint r;
  r.p_W_m = x.p_W_m;
  r.q_WB = x.q_WB.normalized();
  return r;
}
}  // namespace

void ModeMachine::set_mode(Mode m, ModeCause c) noexcept {
  if (m != mode_) {
    ++changes_;
    touchdown_since_s_ = -1.0;
    contact_ = false;
  }
  mode_ = m;
  cause_ = c;
  if (m != Mode::kLand) failsafe_landing_ = false;
}

ReferencePlanParams ModeMachine::plan_params(bool failsafe) const noexcept {
  ReferencePlanParams pp = p_.plan;
  if (failsafe && pp.min_duration_s < p_.failsafe_min_duration_s) {
    pp.min_duration_s = p_.failsafe_min_duration_s;
    if (pp.max_duration_s < pp.min_duration_s) pp.max_duration_s = pp.min_duration_s;
  }
  return pp;
}

bool ModeMachine::plan_stop(double t_s, bool failsafe, ReferencePlan* plan) noexcept {
  const ReferencePoint from = ref_.evaluate(t_s);
  GotoReference g;
  *plan = g.plan(from, t_s, from.p_W_m, from.q_WB, model_, p_.bounds, plan_params(failsafe));
  last_plan_evals_ = plan->evaluations;
  if (!plan->ok()) return false;
  ref_.set_goto(g);
  return true;
}

bool ModeMachine::plan_land(double t_s, bool failsafe, ReferencePlan* plan) noexcept {
  LandReference l;
  *plan = l.plan(ref_.evaluate(t_s), t_s, p_.land, model_, p_.bounds, plan_params(failsafe));
  last_plan_evals_ = plan->evaluations;
  if (!plan->ok()) return false;
  ref_.set_land(l);
  return true;
}

bool ModeMachine::touchdown(const ModeInputs& in) noexcept {
  if (mode_ != Mode::kLand || in.x == nullptr || !in.state_usable) {
    if (contact_ && mode_ == Mode::kLand) {  // no state to judge: go on descending
      ReferencePlan plan;
      plan_land(in.t_s, false, &plan);
    }
    contact_ = false;
    touchdown_since_s_ = -1.0;
    return false;
  }
  // Two stages (docs/flight-modes.md): contact, when the vehicle stops descending while the
  // reference goes on below it (the descent is then held where it is, pressing gently instead
  // of winding the error up); touchdown, when contact lasts touchdown.time_s. Contact ends if
  // the vehicle moves again or the reference is no longer below it (half the lag: hysteresis
  // against noise), and the descent resumes from the held reference.
  const double vz = in.x->v_W_m_s().z();
  const double lag = in.x->p_W_m.z() - ref_.evaluate(in.t_s).p_W_m.z();
  const bool slow = std::abs(vz) < p_.touchdown.max_speed_m_s;
  if (!contact_) {
    if (!(slow && lag > p_.touchdown.min_lag_m)) return false;
    contact_ = true;
    touchdown_since_s_ = in.t_s;
    const ReferencePoint r = ref_.evaluate(in.t_s);
    ref_.set_hold(r.p_W_m, r.q_WB);
    return p_.touchdown.time_s <= 0.0;
  }
  if (!slow || !(lag > 0.5 * p_.touchdown.min_lag_m)) {
    contact_ = false;
    touchdown_since_s_ = -1.0;
    ReferencePlan plan;
    if (!plan_land(in.t_s, false, &plan)) {
      const ReferencePoint r = ref_.evaluate(in.t_s);
      ref_.set_hold(r.p_W_m, r.q_WB);  // stays held; the next contact check decides again
    }
    return false;
  }
  return in.t_s - touchdown_since_s_ >= p_.touchdown.time_s;
}

Command ModeMachine::command(const OperatorCommand* op, const ModeInputs& in, CommandReply* reply) noexcept {
  Command sup = Command::kNone;
  if (op != nullptr && op->verb != OperatorVerb::kNone) {
    CommandReply r;
    r.id = op->id;
    r.verb = op->verb;
    r.refusal = handle(*op, in, &sup, r.detail, sizeof(r.detail));
    if (r.refusal == CommandRefusal::kPrearmFailed) r.prearm_failures = in.prearm_failures;
    if (r.accepted()) ++accepted_; else ++refused_;
    if (reply != nullptr) *reply = r;
  }
  if (sup == Command::kNone && touchdown(in)) {
    sup = Command::kDisarm;
    set_mode(Mode::kDisarmed, ModeCause::kTouchdown);
  }
  return sup;
}

CommandRefusal ModeMachine::handle(const OperatorCommand& op, const ModeInputs& in, Command* sup, char* detail,
                                   std::size_t n) noexcept {
  DetailText t(detail, n);
  const char* verb = "";
  switch (op.verb) {
    case OperatorVerb::kArm: verb = "arm"; break;
    case OperatorVerb::kDisarm: verb = "disarm"; break;
    case OperatorVerb::kTakeoff: verb = "takeoff"; break;
    case OperatorVerb::kLand: verb = "land"; break;
    case OperatorVerb::kHold: verb = "hold"; break;
    case OperatorVerb::kGoto: verb = "goto"; break;
    case OperatorVerb::kTrack: verb = "track"; break;
    case OperatorVerb::kKill: verb = "kill"; break;
    case OperatorVerb::kStatus: verb = "status"; break;
    case OperatorVerb::kNone: verb = "none"; break;
  }
  auto invalid = [&](const char* why) noexcept {
    t.add(verb).add(" is not accepted in mode ").add(to_string(mode_)).add(": ").add(why);
    return CommandRefusal::kInvalidInMode;
  };

  // kill: from every mode, at once.
  if (op.verb == OperatorVerb::kKill) {
    *sup = Command::kDisarm;
    set_mode(Mode::kDisarmed, ModeCause::kKill);
    t.add("zero rotor commands from this tick on");
    return CommandRefusal::kNone;
  }
  if (op.verb == OperatorVerb::kStatus) {  // answered by the server, never sent here
    t.add("status is answered by the operator server");
    return CommandRefusal::kBadArgument;
  }
  const bool in_failsafe = in.supervisor == FlightMode::kFailsafe;
  if (failsafe_landing_) {
    t.add(verb).add(" is not accepted: failsafe landing (").add(to_string(cause_)).add("); only kill is");
    return CommandRefusal::kInvalidInMode;
  }
  if (in_failsafe && op.verb != OperatorVerb::kLand) {
    t.add(verb).add(" is not accepted: failsafe active (").add(to_string(in.reason)).add("); only land and kill are");
    return CommandRefusal::kInvalidInMode;
  }

  switch (op.verb) {
    case OperatorVerb::kArm: {
      if (mode_ != Mode::kDisarmed) return invalid("already armed");
      if (in.prearm_failures != 0) {
        t.add("pre-arm checks failed: ");
        char names[96];
        prearm_names(in.prearm_failures, names, sizeof(names));
        t.add(names);
        return CommandRefusal::kPrearmFailed;
      }
      *sup = Command::kArm;
      if (in.x != nullptr) ref_.set_hold(in.x->p_W_m, in.x->q_WB);
      t.add("armed at idle");
      return CommandRefusal::kNone;  // update() follows the supervisor into armed
    }
    case OperatorVerb::kDisarm:
      if (mode_ == Mode::kDisarmed) return invalid("already disarmed");
      if (mode_ != Mode::kArmed) return invalid("flying: land first (or kill)");
      *sup = Command::kDisarm;
      set_mode(Mode::kDisarmed, ModeCause::kNone);
      t.add("disarmed");
      return CommandRefusal::kNone;

    case OperatorVerb::kTakeoff: {
      if (mode_ == Mode::kDisarmed) return invalid("arm first");
      if (mode_ != Mode::kArmed) return invalid("already flying");
      const double h = std::isnan(op.takeoff_height_m) ? p_.takeoff.height_m : op.takeoff_height_m;
      if (!std::isfinite(h) || !(h > 0.0) || h > p_.max_takeoff_height_m) {
        t.add("takeoff height ").add(h, 3).add(" m outside (0, ").add(p_.max_takeoff_height_m, 2)
            .add("] m (flight.takeoff.max_height_m)");
        return CommandRefusal::kBadArgument;
      }
      if (in.x == nullptr || !in.state_usable) {
        t.add("no fresh valid state to take off from");
        return CommandRefusal::kPrearmFailed;
      }
      TakeoffReference tr;
      const ReferencePlan plan = tr.plan(at_rest(*in.x), 0.0, h, p_.takeoff, model_, p_.bounds, p_.plan);
      last_plan_evals_ = plan.evaluations;
      if (!plan.ok()) {
        t.add("takeoff: ");
        describe_plan(plan, t);
        return plan.status == PlanStatus::kBadInput ? CommandRefusal::kBadArgument : CommandRefusal::kInfeasible;
      }
      ref_.set_takeoff(tr);
      *sup = Command::kTrack;
      set_mode(Mode::kTakeoff, ModeCause::kNone);
      t.add("climbing ").add(h, 2).add(" m, at the top after ").add(tr.end_s(), 2).add(" s");
      return CommandRefusal::kNone;
    }
    default: break;
  }

  // The flying commands.
  if (!flying_mode()) {
    return invalid(mode_ == Mode::kDisarmed ? "arm and take off first" : "take off first");
  }
  const double ts = in.t_s;
  ReferencePlan plan;
  switch (op.verb) {
    case OperatorVerb::kLand:
      if (mode_ == Mode::kLand) return invalid("already landing");
      if (!plan_land(ts, false, &plan)) {
        t.add("land: ");
        describe_plan(plan, t);
        return CommandRefusal::kInfeasible;
      }
      set_mode(Mode::kLand, ModeCause::kNone);
      t.add("descending at ").add(p_.land.descent_rate_m_s, 2).add(" m/s until touchdown");
      return CommandRefusal::kNone;

    case OperatorVerb::kHold:
      if (!plan_stop(ts, false, &plan)) {
        t.add("hold: ");
        describe_plan(plan, t);
        return CommandRefusal::kInfeasible;
      }
      set_mode(Mode::kHold, ModeCause::kNone);
      t.add("holding at ").add(ref_.evaluate(ref_.settled_s()).p_W_m.x(), 3).add(" ")
          .add(ref_.evaluate(ref_.settled_s()).p_W_m.y(), 3).add(" ")
          .add(ref_.evaluate(ref_.settled_s()).p_W_m.z(), 3);
      return CommandRefusal::kNone;

    case OperatorVerb::kGoto: {
      const ReferencePoint from = ref_.evaluate(ts);
      Quat q = from.q_WB;
      if (op.goto_attitude == OperatorCommand::GotoAttitude::kYaw) q = quat_from_euler_zyx(op.goto_yaw_rad, 0.0, 0.0);
      if (op.goto_attitude == OperatorCommand::GotoAttitude::kQuaternion) q = op.goto_q_WB;
      if (!op.goto_p_W_m.allFinite() || !q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-3) {
        t.add("goto: target not finite / not a unit quaternion");
        return CommandRefusal::kBadArgument;
      }
      GotoReference g;
      plan = g.plan(from, ts, op.goto_p_W_m, q.normalized(), model_, p_.bounds, p_.plan);
      last_plan_evals_ = plan.evaluations;
      if (!plan.ok()) {
        t.add("goto: ");
        describe_plan(plan, t);
        return plan.status == PlanStatus::kBadInput ? CommandRefusal::kBadArgument : CommandRefusal::kInfeasible;
      }
      ref_.set_goto(g);
      set_mode(Mode::kGoto, ModeCause::kNone);
      t.add("arriving after ").add(plan.duration_s, 2).add(" s");
      return CommandRefusal::kNone;
    }

    case OperatorVerb::kTrack: {
      const SampledTrajectory* traj = slots_ != nullptr ? slots_->get(op.track_slot) : nullptr;
      if (traj == nullptr || !traj->valid()) {
        t.add("track: no valid trajectory loaded in slot ").add_int(op.track_slot);
        return CommandRefusal::kBadArgument;
      }
      // Onto the trajectory, its t = 0 now (or at the given time), from the reference in use
      // (continuous).
      const double t0 = op.track_t0_ns == std::numeric_limits<std::int64_t>::min()
                            ? ts
                            : hal::flight_time_s(op.track_t0_ns, in.takeoff_ns);
      if (!std::isfinite(t0) || std::abs(t0 - ts) > 1e6) {
        t.add("track: start time not finite / more than 1e6 s away");
        return CommandRefusal::kBadArgument;
      }
      const double t_shift = t0 - traj->start_s();
      const ShiftedReference base(*traj, t_shift);
      const ReferencePoint from = ref_.evaluate(ts);
      ReferenceBlend blend;
      plan = plan_blend(base, from, ts, model_, p_.bounds, p_.plan, blend);
      int evals = plan.evaluations;
      if (!plan.ok()) {
        last_plan_evals_ = evals;
        t.add("track: switching onto the trajectory: ");
        describe_plan(plan, t);
        return plan.status == PlanStatus::kBadInput ? CommandRefusal::kBadArgument : CommandRefusal::kInfeasible;
      }
      // The stop after its end, from the sample there onto its last pose.
      const double t_end = t_shift + traj->end_s();
      if (!(t_end > ts)) {
        t.add("track: the trajectory has ended before now (started ").add(ts - t0, 3).add(" s ago, lasts ")
            .add(traj->end_s() - traj->start_s(), 3).add(" s)");
        return CommandRefusal::kBadArgument;
      }
      const ReferencePoint end = t_end >= blend.end_s() ? traj->evaluate(traj->end_s()) : blend.evaluate(base, t_end);
      GotoReference stop;
      const ReferencePlan sp = stop.plan(end, t_end, end.p_W_m, end.q_WB, model_, p_.bounds, p_.plan);
      last_plan_evals_ = evals + sp.evaluations;
      if (!sp.ok()) {
        t.add("track: stopping at the trajectory's end: ");
        describe_plan(sp, t);
        return sp.status == PlanStatus::kBadInput ? CommandRefusal::kBadArgument : CommandRefusal::kInfeasible;
      }
      ref_.set_track(*traj, op.track_slot, t_shift, blend, stop);
      set_mode(Mode::kTrack, ModeCause::kNone);
      t.add("on the trajectory after ").add(plan.duration_s, 2).add(" s, ends at t=").add(t_end, 2)
          .add(" s, at rest ").add(stop.end_s() - t_end, 2).add(" s later");
      return CommandRefusal::kNone;
    }
    default: break;
  }
  t.add("unknown command");
  return CommandRefusal::kBadArgument;
}

Command ModeMachine::fly_scenario(const Reference& scenario, const ModeInputs& in) noexcept {
  (void)in;
  if (mode_ != Mode::kArmed) return Command::kTrack;  // the supervisor refuses and counts it
  ref_.set_scenario(scenario);
  set_mode(Mode::kTrack, ModeCause::kNone);
  return Command::kTrack;
}

void ModeMachine::update(const ModeInputs& in, FlightMode supervisor_after, FailsafeReason reason_after) noexcept {
  switch (supervisor_after) {
    case FlightMode::kDisarmed:
      if (mode_ != Mode::kDisarmed) set_mode(Mode::kDisarmed, ModeCause::kSupervisorDisarm);
      return;
    case FlightMode::kArmed:
      if (mode_ != Mode::kArmed) {
        if (in.x != nullptr && mode_ == Mode::kDisarmed) ref_.set_hold(in.x->p_W_m, in.x->q_WB);
        set_mode(Mode::kArmed, ModeCause::kNone);
      }
      return;
    case FlightMode::kTracking:
    case FlightMode::kFailsafe:
      break;
  }
  if (!flying_mode()) set_mode(Mode::kHold, ModeCause::kNone);  // defensive: flying without a mode
  const double ts = in.t_s;
  ReferencePlan plan;

  // The reference must stay finite: else hold the last finite pose.
  const ReferencePoint now = ref_.evaluate(ts);
  if (!reference_point_valid(now)) {
    ref_.set_hold(last_valid_.p_W_m, last_valid_.q_WB);
    set_mode(Mode::kHold, ModeCause::kReferenceInvalid);
    return;
  }
  last_valid_ = now;

  // A failsafe the supervisor entered this tick.
  if (in.supervisor != FlightMode::kFailsafe && supervisor_after == FlightMode::kFailsafe) {
    switch (reason_after) {
      case FailsafeReason::kNmpcUnhealthy:
      case FailsafeReason::kOutputInvalid: {
        const ModeCause c = reason_after == FailsafeReason::kNmpcUnhealthy ? ModeCause::kNmpcFailsafe
                                                                            : ModeCause::kOutputFailsafe;
        if (mode_ == Mode::kLand) break;  // already coming down: keep landing
        if (plan_stop(ts, true, &plan)) {
          set_mode(Mode::kHold, c);
        } else {
          ref_.set_hold(now.p_W_m, now.q_WB);
          set_mode(Mode::kHold, ModeCause::kPlanFailed);
        }
        return;
      }
      case FailsafeReason::kActuatorError:
        if (mode_ != Mode::kLand) {
          if (plan_land(ts, true, &plan)) {
            set_mode(Mode::kLand, ModeCause::kActuatorFailsafe);
          } else {
            ref_.set_hold(now.p_W_m, now.q_WB);
            set_mode(Mode::kHold, ModeCause::kPlanFailed);
            return;
          }
        }
        cause_ = ModeCause::kActuatorFailsafe;
        failsafe_landing_ = true;
        return;
      default:
        break;  // state lost: the supervisor's hover hold; the mode resumes when it recovers
    }
  }

  // A degraded state stream: land (once).
  if (in.state_degraded && !failsafe_landing_) {
    if (mode_ == Mode::kLand || plan_land(ts, true, &plan)) {
      set_mode(Mode::kLand, ModeCause::kStateDegraded);
      failsafe_landing_ = true;
    }
    return;
  }

  // Progress: at rest at the end of the takeoff, the go-to, the track's stop.
  if ((mode_ == Mode::kTakeoff || mode_ == Mode::kGoto || mode_ == Mode::kTrack) && ts >= ref_.settled_s())
    set_mode(Mode::kHold, ModeCause::kNone);
}

}  // namespace omav::flight
