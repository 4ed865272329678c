#include "app/omav_fc/dds_node.hpp"

#include <array>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <ctime>

#include <pthread.h>
#include <sched.h>
#include <limits>
#include <utility>

#include "app/omav_fc/flight_runtime.hpp"
#include "app/runtime/cpu_affinity.hpp"
#include "app/ops/command_text.hpp"
#include "app/ops/operator_server.hpp"
#include "drivers/dds/dds_state_input.hpp"
#include "drivers/dds/input_messages.hpp"
#include "drivers/dds/output_messages.hpp"
#include "drivers/dds/participant.hpp"
#include "drivers/dds/ros2_time.hpp"
#include "drivers/dds/trajectory_conversion.hpp"

namespace omav::fc {

namespace {

std::int64_t mono_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t period_ns(double hz) { return static_cast<std::int64_t>(1e9 / hz + 0.5); }

void bump(std::atomic<std::uint64_t>& a) noexcept { a.fetch_add(1, std::memory_order_relaxed); }

dds::DdsParams dds_params(const config::DdsConfig& c) {
  dds::DdsParams p;
  p.domain_id = c.domain_id;
  p.ns = c.ns;
  return p;
}

dds::DdsStateParams state_params(const config::DdsConfig& c) {
  dds::DdsStateParams p;
  p.frame_id = c.world_frame_id;
  p.child_frame_id = c.body_frame_id;
  p.stamp.max_age_ns = c.odometry_max_age_ns;
  p.stamp.future_tolerance_ns = c.odometry_future_tolerance_ns;
  p.clock.estimate = c.sender_clock_estimate;
  p.clock.fixed_offset_ns = 0;  // estimate off: the sender is on this host's CLOCK_MONOTONIC
  return p;
}

// One output topic's schedule: due() at most once per period, never bunching after a stall.
struct Rate {
  std::int64_t period_ns{0}, next_ns{0};
  bool due(std::int64_t now) noexcept {
    if (now < next_ns) return false;
    next_ns = (now - next_ns > period_ns) ? now + period_ns : next_ns + period_ns;
    return true;
  }
};

}  // namespace

// The allocation thread's view of the DDS odometry: DdsStateInput's LatestSlot (wait-free)
// with the stamp moved from CLOCK_MONOTONIC onto runtime time (hal/time_base.hpp).
class RuntimeStampedOdometry final : public hal::StateInput {
 public:
  explicit RuntimeStampedOdometry(dds::DdsStateInput& in) noexcept : in_(in) {}
  void bind(const hal::TimeBase& tb) noexcept { tb_ = tb; }
  bool read_latest(hal::StateMeasurement& out) noexcept override {
    if (!in_.read_latest(out)) return false;
    out.stamp_ns = tb_.runtime_from_monotonic(out.stamp_ns);
    return true;
  }

 private:
  dds::DdsStateInput& in_;
  hal::TimeBase tb_;
};

struct DdsNode::Impl {
  config::DdsConfig cfg;
  DdsNodeHooks hooks;
  hal::TimeBase tb;
  dds::Participant participant;
  std::unique_ptr<dds::DdsStateInput> odometry;     // null unless odometry is the state input
  std::unique_ptr<RuntimeStampedOdometry> state;
  dds::Reader trajectory_in, pose_in, operator_in;
  dds::Writer reply_out, status_out, reference_out, wrench_out, disturbance_out, actuators_out, path_out;
  dds::StringMsg reply_msg;
  dds::StatusMsg status_msg;
  dds::PoseStampedMsg reference_msg;
  dds::WrenchStampedMsg wrench_msg, disturbance_msg;
  dds::JointStateMsg actuators_msg;
  dds::PathMsg path_msg;
  std::unique_ptr<HorizonView> horizon;             // io thread's copy (~14 KB: not on its stack)
  std::array<std::int64_t, HorizonView::kMaxNodes> path_stamps{};
  std::vector<TrajectorySample> traj_buf;           // command/trajectory, converted (start-up)
  std::string traj_topic;
  // Sender-clock offset for trajectory stamps (io thread → command thread).
  std::atomic<bool> offset_ready{false};
  std::atomic<std::int64_t> offset_ns{0};
  std::uint32_t next_id{0x40000000u};               // ids of DDS commands (socket ids stay below)
  // The io thread sleeps on this: woken at once by an odometry sample (else after a poll period).
  dds_entity_t waitset{0}, odometry_ready{0};

  Impl(const config::DdsConfig& c, bool odom, DdsNodeHooks h)
      : cfg(c),
        hooks(std::move(h)),
        participant(dds_params(c)),
        trajectory_in(participant, dds::kTrajectoryTopic),
        pose_in(participant, dds::kPoseCommandTopic),
        operator_in(participant, dds::kOperatorCommandTopic),
        reply_out(participant, dds::kCommandReplyTopic),
        status_out(participant, dds::kStatusTopic),
        reference_out(participant, dds::kReferenceTopic),
        wrench_out(participant, dds::kWrenchTopic),
        disturbance_out(participant, dds::kDisturbanceTopic),
        actuators_out(participant, dds::kActuatorsTopic),
        path_out(participant, dds::kPredictedPathTopic),
        reference_msg(c.world_frame_id.c_str()),
        wrench_msg(c.body_frame_id.c_str()),
        disturbance_msg(c.body_frame_id.c_str()),
        path_msg(c.world_frame_id.c_str()),
        horizon(std::make_unique<HorizonView>()),
        traj_buf(SampledTrajectory::kCapacity),
        traj_topic(participant.dds_topic_name(dds::kTrajectoryTopic)) {
    if (odom) {
      odometry = std::make_unique<dds::DdsStateInput>(participant, state_params(c));
      state = std::make_unique<RuntimeStampedOdometry>(*odometry);
      if (c.odometry_handover == config::DdsConfig::OdometryHandover::kListener) {
        odometry->enable_listener();  // Cyclone's delivering thread polls; the io thread never does
      } else {
        waitset = dds_create_waitset(participant.handle());
        odometry_ready = dds_create_readcondition(odometry->reader().handle(), DDS_ANY_STATE);
        if (waitset < 0 || odometry_ready < 0 || dds_waitset_attach(waitset, odometry_ready, 0) < 0)
          throw dds::DdsError("odometry waitset", waitset < 0 ? waitset : odometry_ready);
      }
    }
  }
  ~Impl() {
    if (odometry_ready > 0) dds_delete(odometry_ready);
    if (waitset > 0) dds_delete(waitset);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

DdsNode::DdsNode(const config::DdsConfig& cfg, bool odometry_as_state, DdsNodeHooks hooks)
    : impl_(std::make_unique<Impl>(cfg, odometry_as_state, std::move(hooks))) {}

DdsNode::~DdsNode() { stop(); }

hal::StateInput* DdsNode::state_input() noexcept { return impl_->state.get(); }

void DdsNode::bind(const hal::TimeBase& tb) noexcept {
  impl_->tb = tb;
  if (impl_->state) impl_->state->bind(tb);
}

void DdsNode::start() {
  stop_.store(false);
  io_ = std::thread([this] { io_loop(); });
  cmd_ = std::thread([this] { command_loop(); });
}

void DdsNode::stop() {
  stop_.store(true);
  if (io_.joinable()) io_.join();
  if (cmd_.joinable()) cmd_.join();
}

bool set_dds_thread_fifo(int priority) noexcept {
  if (priority <= 0) return true;
  sched_param sp{};
  sp.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
}

void DdsNode::pin(int cpu, const char* name) {
  const std::string w = runtime::pin_this_thread_or_warn(name, cpu);
  if (w.empty()) return;
  bump(c_.pin_refused);
  std::fprintf(stderr, "omav_fc: dds: %s\n", w.c_str());
}

// ---- io thread: odometry in, outputs out ----------------------------------------------------
void DdsNode::io_loop() {
  Impl& m = *impl_;
  pin(m.cfg.cpu, "dds io");
  if (!set_dds_thread_fifo(m.cfg.fifo_priority))
    std::fprintf(stderr, "omav_fc: dds: SCHED_FIFO %d refused for the io thread (running SCHED_OTHER)\n",
                 m.cfg.fifo_priority);
  const config::DdsRatesHz& r = m.cfg.rates;
  Rate status{period_ns(r.status), 0}, reference{period_ns(r.reference), 0}, wrench{period_ns(r.wrench), 0},
      disturbance{period_ns(r.disturbance), 0}, actuators{period_ns(r.actuators), 0},
      path{period_ns(r.predicted_path), 0};
  bool have_horizon = false;
  const auto poll_period = std::chrono::nanoseconds(period_ns(m.cfg.poll_rate_hz));
  OutputView v;
  bool have_view = false;
  auto publish_msg = [&](dds::Writer& w, const void* msg, std::atomic<std::uint64_t>& sent) {
    if (w.write(msg)) bump(sent);
    else bump(c_.writes_failed);
  };
  io_cpu_.start();
  while (!stop_.load(std::memory_order_acquire)) {
    io_cpu_.begin();
    const std::int64_t now = mono_ns();
    if (m.odometry) {
      if (!m.odometry->listener_enabled()) m.odometry->poll(now);
      std::int64_t offset = 0;
      if (m.odometry->offset_ns(offset)) {
        m.offset_ns.store(offset, std::memory_order_relaxed);
        m.offset_ready.store(true, std::memory_order_release);
      }
    }
    if (m.hooks.output_view && m.hooks.output_view(v)) have_view = true;
    if (have_view && m.tb.valid()) {
      const std::int64_t stamp = m.tb.monotonic_from_runtime(v.now_ns);  // header.stamp: CLOCK_MONOTONIC
      if (reference.due(now)) {
        m.reference_msg.fill(stamp, v.p_ref_W_m, v.q_ref_WB);
        publish_msg(m.reference_out, &m.reference_msg.msg(), c_.reference_sent);
      }
      if (wrench.due(now)) {
        m.wrench_msg.fill(stamp, Wrench::from_stacked(v.wrench_cmd));
        publish_msg(m.wrench_out, &m.wrench_msg.msg(), c_.wrench_sent);
      }
      if (disturbance.due(now)) {
        m.disturbance_msg.fill_disturbance(stamp, v.d_hat, v.q_WB);
        publish_msg(m.disturbance_out, &m.disturbance_msg.msg(), c_.disturbance_sent);
      }
      if (actuators.due(now)) {
        m.actuators_msg.fill(v.sent);
        publish_msg(m.actuators_out, &m.actuators_msg.msg(), c_.actuators_sent);
      }
    }
    // predicted_path: the newest horizon at its rate (none while not flying on the NMPC).
    if (m.hooks.horizon && m.hooks.horizon(*m.horizon)) have_horizon = true;
    if (have_horizon && m.tb.valid() && path.due(now)) {
      const HorizonView& h = *m.horizon;
      for (int k = 0; k < h.n; ++k)
        m.path_stamps[static_cast<std::size_t>(k)] = m.tb.monotonic_from_runtime(h.stamp_ns[static_cast<std::size_t>(k)]);
      if (m.path_msg.fill(m.path_stamps.data(), h.x.data(), static_cast<std::size_t>(h.n)))
        publish_msg(m.path_out, &m.path_msg.msg(), c_.path_sent);
      have_horizon = false;  // a path is sent once; the next one when a new horizon came
    }
    if (m.hooks.status && status.due(now)) {
      const ops::StatusSnapshot s = m.hooks.status();
      const bool nominal = std::string(s.failsafe) == "none";
      const std::uint8_t level = !s.state_valid ? dds::StatusMsg::kStale
                                 : nominal      ? dds::StatusMsg::kOk
                                                : dds::StatusMsg::kWarn;
      char msg[128];
      std::snprintf(msg, sizeof msg, "mode %s, controller %s, failsafe %s", s.mode, s.controller, s.failsafe);
      dds::StatusMsg& st = m.status_msg;
      st.reset(level, msg);
      st.add("mode", s.mode);
      st.add("armed", s.armed ? "yes" : "no");
      st.add("controller", s.controller);
      st.add("failsafe", s.failsafe);
      st.add("state_valid", s.state_valid ? "yes" : "no");
      st.add("state_age_s", s.state_age_s);
      st.add("t_s", s.t_s);
      st.add("prearm_failures", static_cast<std::int64_t>(s.prearm_failures));
      st.add("commands_accepted", static_cast<std::int64_t>(s.commands_accepted));
      st.add("commands_refused", static_cast<std::int64_t>(s.commands_refused));
      if (m.odometry) {
        const dds::DdsStateCounters& oc = m.odometry->counters();
        auto n = [](const std::atomic<std::uint64_t>& a) { return static_cast<std::int64_t>(a.load()); };
        st.add("odometry_received", n(oc.received));
        st.add("odometry_accepted", n(oc.accepted));
        st.add("odometry_wrong_frame", n(oc.wrong_frame));
        st.add("odometry_non_finite", n(oc.non_finite));
        st.add("odometry_quaternion", n(oc.quaternion));
        st.add("odometry_bad_stamp", n(oc.bad_stamp));
        st.add("odometry_implausible", n(oc.implausible));
        st.add("odometry_stamp_future", n(oc.stamp_future));
        st.add("odometry_stamp_too_old", n(oc.stamp_too_old));
        st.add("odometry_publishers", static_cast<std::int64_t>(m.odometry->reader().matched()));
      }
      st.add("dds_commands_accepted", static_cast<std::int64_t>(c_.accepted.load()));
      st.add("dds_commands_refused", static_cast<std::int64_t>(c_.refused.load()));
      publish_msg(m.status_out, &st.msg(), c_.status_sent);
    }
    io_cpu_.end();
    // Until the next odometry sample (woken at once: the hand-over adds no poll delay), at
    // most one poll period (the outputs' schedule).
    if (m.waitset > 0)
      dds_waitset_wait(m.waitset, nullptr, 0, static_cast<dds_duration_t>(poll_period.count()));
    else
      std::this_thread::sleep_for(poll_period);
  }
  io_cpu_.finish();
}

// ---- command thread: commands in, replies out ------------------------------------------------
void DdsNode::command_loop() {
  Impl& m = *impl_;
  pin(m.cfg.cpu, "dds command");
  auto reply = [&](const std::string& text, bool accepted) {
    bump(accepted ? c_.accepted : c_.refused);
    m.reply_msg.set(text.c_str());
    if (!m.reply_out.write(&m.reply_msg.msg())) bump(c_.replies_not_written);
  };
  auto submit = [&](flight::OperatorCommand cmd) {
    cmd.id = m.next_id++;
    try {
      const flight::CommandReply r = m.hooks.command(cmd);
      reply(ops::reply_text(r), r.refusal == flight::CommandRefusal::kNone);
    } catch (const ops::HandlerUnavailable& e) {
      reply(ops::refusal_text(ops::wire::kUnavailable, e.what()), false);
    }
  };
  cmd_cpu_.start();
  while (!stop_.load(std::memory_order_acquire)) {
    cmd_cpu_.begin();
    m.operator_in.take<std_msgs_msg_dds__String_>([&](const std_msgs_msg_dds__String_& msg, const dds_sample_info_t&) {
      bump(c_.operator_lines);
      dds::CommandText text;
      const dds::CommandTextError te = dds::command_text_from_msg(msg, text);
      if (te != dds::CommandTextError::kNone) {
        reply(ops::refusal_text(ops::wire::kLineTooLong, dds::to_string(te)), false);
        return;
      }
      const ops::ParsedCommand p = ops::parse_command(text.text.data());
      if (!p.ok()) {
        reply(ops::refusal_text(ops::wire_reason(p.error), p.message), false);
      } else if (p.command.verb == flight::OperatorVerb::kTrack) {
        reply(ops::refusal_text(ops::wire::kMalformed,
                                "track FILE is not taken over DDS (the file is on the sender's machine): publish the "
                                "trajectory on " + m.traj_topic),
              false);
      } else if (p.command.verb == flight::OperatorVerb::kStatus) {
        bump(c_.accepted);
        m.reply_msg.set(ops::status_text(m.hooks.status()).c_str());
        if (!m.reply_out.write(&m.reply_msg.msg())) bump(c_.replies_not_written);
      } else {
        submit(p.command);
      }
    });
    m.pose_in.take<geometry_msgs_msg_dds__PoseStamped_>(
        [&](const geometry_msgs_msg_dds__PoseStamped_& msg, const dds_sample_info_t&) {
          bump(c_.poses);
          const std::string topic = m.participant.dds_topic_name(dds::kPoseCommandTopic);
          if (msg.header.frame_id == nullptr || m.cfg.world_frame_id != msg.header.frame_id) {
            reply(ops::refusal_text("bad_argument", topic + ": header.frame_id '" +
                                                        std::string(msg.header.frame_id ? msg.header.frame_id : "") +
                                                        "' (expected '" + m.cfg.world_frame_id + "')"),
                  false);
            return;
          }
          dds::PoseCommand pc;
          const dds::OdometryError e = dds::pose_command_from_msg(msg, 1e-3, pc);
          if (e != dds::OdometryError::kNone) {
            reply(ops::refusal_text("bad_argument", topic + ": " + dds::to_string(e)), false);
            return;
          }
          flight::OperatorCommand cmd;
          cmd.verb = flight::OperatorVerb::kGoto;
          cmd.goto_p_W_m = pc.p_W_m;
          cmd.goto_attitude = flight::OperatorCommand::GotoAttitude::kQuaternion;
          cmd.goto_q_WB = pc.q_WB;
          submit(cmd);
        });
    m.trajectory_in.take<trajectory_msgs_msg_dds__MultiDOFJointTrajectory_>(
        [&](const trajectory_msgs_msg_dds__MultiDOFJointTrajectory_& msg, const dds_sample_info_t&) {
          bump(c_.trajectories);
          const dds::TrajectoryConversion tc = dds::trajectory_from_msg(msg, m.traj_buf.data(), m.traj_buf.size());
          if (!tc.ok()) {
            reply(ops::refusal_text("bad_argument", dds::describe(tc, m.traj_topic)), false);
            return;
          }
          // header.stamp: 0 = now (ROS convention); else the sender's clock → CLOCK_MONOTONIC
          // (the odometry's offset estimate; offset 0 without the estimate) → runtime time.
          std::int64_t t0 = std::numeric_limits<std::int64_t>::min();
          if (tc.header_stamp_ns != 0) {
            std::int64_t offset = 0;
            if (m.cfg.sender_clock_estimate) {
              if (!m.offset_ready.load(std::memory_order_acquire)) {
                reply(ops::refusal_text("bad_argument", m.traj_topic +
                                                            ": header.stamp given but no sender-clock offset known yet "
                                                            "(no odometry received): stamp 0 means now"),
                      false);
                return;
              }
              offset = m.offset_ns.load(std::memory_order_relaxed);
            }
            t0 = m.tb.runtime_from_monotonic(hal::saturating_add(tc.header_stamp_ns, offset));
          }
          try {
            const flight::CommandReply r = m.hooks.track(m.traj_topic, m.traj_buf.data(), tc.n, tc.columns, t0);
            reply(ops::reply_text(r), r.refusal == flight::CommandRefusal::kNone);
          } catch (const ops::HandlerUnavailable& e) {
            reply(ops::refusal_text(ops::wire::kUnavailable, e.what()), false);
          }
        });
    cmd_cpu_.end();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  cmd_cpu_.finish();
}

nlohmann::json DdsNode::summary() const {
  const Impl& m = *impl_;
  auto n = [](const std::atomic<std::uint64_t>& a) { return a.load(); };
  nlohmann::json j{{"domain_id", m.cfg.domain_id},
                   {"namespace", m.cfg.ns},
                   {"operator_lines", n(c_.operator_lines)},
                   {"poses", n(c_.poses)},
                   {"trajectories", n(c_.trajectories)},
                   {"commands_accepted", n(c_.accepted)},
                   {"commands_refused", n(c_.refused)},
                   {"replies_not_written", n(c_.replies_not_written)},
                   {"writes_failed", n(c_.writes_failed)},
                   {"sent", {{"status", n(c_.status_sent)},
                             {"reference", n(c_.reference_sent)},
                             {"wrench", n(c_.wrench_sent)},
                             {"disturbance", n(c_.disturbance_sent)},
                             {"actuators", n(c_.actuators_sent)},
                             {"predicted_path", n(c_.path_sent)}}},
                   {"affinity", {{"cpu", m.cfg.cpu}, {"pin_refused", n(c_.pin_refused)},
                                 {"other_threads", cyclone_threads_affinity()}}},
                   {"cpu", {{"io", io_cpu_.summary()},
                            {"command", cmd_cpu_.summary()},
                            {"other_threads_cpu_s", cyclone_threads_cpu()}}}};
  if (m.odometry) {
    const dds::DdsStateCounters& oc = m.odometry->counters();
    j["odometry"] = {{"received", n(oc.received)},         {"accepted", n(oc.accepted)},
                     {"wrong_frame", n(oc.wrong_frame)},   {"non_finite", n(oc.non_finite)},
                     {"quaternion", n(oc.quaternion)},     {"bad_stamp", n(oc.bad_stamp)},
                     {"implausible", n(oc.implausible)},   {"stamp_future", n(oc.stamp_future)},
                     {"stamp_too_old", n(oc.stamp_too_old)}, {"publishers_matched", m.odometry->reader().matched()},
                     {"sender_offset_ns", m.odometry->published_offset_ns()},
                     {"sender_resyncs", m.odometry->published_resyncs()},
                     {"handover", m.odometry->listener_enabled() ? "listener" : "io_thread"},
                     {"poll_overlaps", m.odometry->poll_overlaps()}};
  }
  return j;
}

}  // namespace omav::fc
