// can_plant_emulator: stands on the other end of the CAN bus as the vehicle's ESCs and tilt
// servos (issue 6). It decodes uavcan.equipment.esc.RawCommand and actuator.ArrayCommand
// from omav_fc's node, drives the simulated plant (sim_hal/plant, config `sim:`) in real
// time, publishes uavcan.equipment.esc.Status (one node per ESC) and actuator.Status (one
// node per servo) and streams the plant's state to omav_fc over loopback UDP (packet format:
// drivers/udp_state/state_packet.hpp; stamp_ns is this process's CLOCK_MONOTONIC) and/or, with
// --state-out dds|both, as ROS 2 nav_msgs/Odometry over DDS (odometry_out.hpp; issue 13: pose
// in dds.world_frame_id, twist in dds.body_frame_id as REP 105 says, header.stamp the same
// CLOCK_MONOTONIC instant; domain dds.domain_id or --dds-domain; CYCLONEDDS_URI unset: the
// loopback-only configuration config/cyclonedds-loopback.xml). A program,
// so it lives in app/: it reads the config through app/config, maps raw commands to rotor
// speeds with the driver's map (drivers/can_hal/rotor_raw_map.hpp) and takes its clock and
// SIGINT/SIGTERM handling from app/runtime.
//
//   can_plant_emulator [--config FILE] [--iface vcan0] [--state-port 47800] [--duration S]
//                      [--telemetry-hz 20] [--start X,Y,Z] [--silent-esc SLOT --fault-at S]
//                      [--esc-errors SLOT] [--fifo PRIO] [--scenario NAME] [--wait-for-arm]
//                      [--phase-us US] [--lead-us US] [--state-out udp|dds|both] [--dds-domain N]
//
// Timing (real time, CLOCK_MONOTONIC): one wake-up per state period (1/state_rate, 5 ms) on a
// grid phased --phase-us (default: omav_fc's allocation phase from the config − --lead-us,
// 1 ms, so a sample reaches omav_fc just before its allocation tick reads it). Each wake-up
// steps the physics (1/physics_rate) up to the wake-up's grid time and sends the state of
// that instant stamped with it; a received command acts from its kernel receive time (frame
// stamp) on, as on a real ESC, not from the next wake-up. Telemetry goes out every
// 1/--telemetry-hz of plant time, one sendmmsg per wake-up.
//
// --scenario NAME: start in the scenario reference's state at t = 0 (position, attitude,
// velocity, rate — as omav_sim and omav_fc --hal sim start). --wait-for-arm: the plant is
// frozen (not stepped; its samples still go out, stamped now) until the first RawCommand
// with a non-zero slot, so a vehicle can be armed where the scenario starts (as omav_fc's
// --hal sim world is frozen until take-off). Both are used by the closed-loop HIL test
// (tests/drivers/can_hal/hil_closed_loop.sh).
//
// Inverse maps (config `can:`): rotor r's speed = speed_for_raw (rotor_raw_map.hpp) of
// RawCommand.cmd[esc_index[r]] · direction[r]; unit u's tilt = (position(actuator_id[u]) −
// offset[u]) · sign[u]. All raw commands zero = disarmed. ESC node ids: esc_node_base + slot,
// servo node ids: servo_node_base + u (defaults 10 and 40).
#include <CLI/CLI.hpp>
#include <pthread.h>
#include <sched.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "app/can_plant_emulator/odometry_out.hpp"
#include "app/config/can_config.hpp"
#include "app/config/dds_config.hpp"
#include "app/config/runtime_config.hpp"
#include "app/config/scenario_config.hpp"
#include "app/config/sim_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "app/runtime/periodic_loop.hpp"
#include "app/runtime/signals.hpp"
#include "drivers/can_hal/rotor_raw_map.hpp"
#include "drivers/dronecan/messages.hpp"
#include "drivers/dronecan/reassembler.hpp"
#include "drivers/dronecan/transfer.hpp"
#include "drivers/socketcan/socketcan.hpp"
#include "drivers/udp_state/udp_state.hpp"
#include "sim_hal/plant/plant.hpp"

namespace dc = omav::drivers::dronecan;
using omav::runtime::monotonic_ns;

namespace {

// Telemetry of one wake-up is collected and goes out in one sendmmsg (SocketCan::
// try_send_batch): ~40 frames for 12 esc.Status + 6 actuator.Status in one syscall instead of
// 40. A transfer that does not fit the batch, or whose frames the kernel refuses, is dropped
// whole or from the refused frame on (counted: drop-newest as in the driver).
struct Publisher {
  omav::drivers::socketcan::SocketCan& can;
  std::uint64_t frames{0}, dropped{0}, transfers{0}, batches{0};
  std::array<dc::TransferIdCounter, 128> tid{};
  std::array<dc::CanFrame, omav::drivers::socketcan::SocketCan::kMaxBatch> batch{};
  std::size_t n{0};
  void publish(const dc::DataType& t, std::uint8_t node, const std::uint8_t* p, std::size_t len) {
    if (batch.size() - n < dc::kMaxFramesPerTransfer) flush();
    const std::size_t k = dc::make_frames({&t, 16, node, tid[node % tid.size()].next()}, p, len, 0, batch.data() + n,
                                          dc::kMaxFramesPerTransfer);
    n += k;
    ++transfers;
  }
  void flush() {
    if (n == 0) return;
    omav::drivers::socketcan::TxResult why;
    const std::size_t sent = can.try_send_batch(batch.data(), n, &why);
    frames += sent;
    dropped += n - sent;
    ++batches;
    n = 0;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"can_plant_emulator: simulated ESCs, servos and plant on a CAN bus"};
  std::string config = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml", iface = "vcan0", start = "0,0,0";
  int port = 47800, silent_esc = -1, esc_errors = -1, fifo = 0, esc_node_base = 10, servo_node_base = 40;
  double duration = 0, telemetry_hz = 20, fault_at = 0;
  std::string scenario_name;
  bool wait_for_arm = false;
  int phase_us = -1, lead_us = 1000;
  std::string state_out_kind = "udp";
  int dds_domain = -1;
  app.add_option("--config", config, "configuration file");
  app.add_option("--iface", iface, "CAN interface");
  app.add_option("--state-port", port, "UDP port of omav_fc's state input on 127.0.0.1")->check(CLI::Range(1, 65535));
  app.add_option("--duration", duration, "stop after S seconds (0: until killed)");
  app.add_option("--telemetry-hz", telemetry_hz, "esc/actuator Status rate per device")->check(CLI::Range(1.0, 200.0));
  app.add_option("--start", start, "initial position X,Y,Z [m] (the scenario's reference start)");
  app.add_option("--silent-esc", silent_esc, "fault: this ESC slot stops reporting at --fault-at");
  app.add_option("--esc-errors", esc_errors, "fault: this ESC slot's error_count rises from --fault-at");
  app.add_option("--fault-at", fault_at, "fault start [s]");
  app.add_option("--fifo", fifo, "SCHED_FIFO priority (0: off)")->check(CLI::Range(0, 99));
  app.add_option("--esc-node-base", esc_node_base)->check(CLI::Range(1, 100));
  app.add_option("--servo-node-base", servo_node_base)->check(CLI::Range(1, 100));
  app.add_option("--scenario", scenario_name, "start in this scenario's reference state at t=0 (overrides --start)");
  app.add_flag("--wait-for-arm", wait_for_arm, "plant frozen until the first non-zero RawCommand");
  app.add_option("--phase-us", phase_us,
                 "wake-up phase on the CLOCK_MONOTONIC grid of state periods (default: the config's "
                 "runtime allocation phase − --lead-us)");
  app.add_option("--lead-us", lead_us, "how long before omav_fc's allocation tick a state sample is sent")
      ->check(CLI::Range(0, 100000));
  app.add_option("--state-out", state_out_kind,
                 "udp (default): the state packet to 127.0.0.1:--state-port; dds: nav_msgs/Odometry on "
                 "rt/<dds.namespace>/odometry; both")
      ->check(CLI::IsMember({"udp", "dds", "both"}));
  app.add_option("--dds-domain", dds_domain, "--state-out dds|both: ROS domain id (default: the config's dds.domain_id)")
      ->check(CLI::Range(0, 232));
  CLI11_PARSE(app, argc, argv);
  const bool udp_out = state_out_kind != "dds", dds_out = state_out_kind != "udp";

  omav::config::CanConfig cc;
  omav::sim::PlantParams pp;
  omav::RigidBodyState x0;
  omav::config::DdsConfig dds_cfg;
  try {
    const auto root = omav::config::YamlNode::load_file(config);
    const auto vehicle = omav::config::parse_vehicle(root);
    pp = omav::config::parse_sim(root, vehicle, true);
    cc = omav::config::parse_can(root);
    dds_cfg = omav::config::parse_dds(root);
    if (dds_domain >= 0) dds_cfg.domain_id = static_cast<std::uint32_t>(dds_domain);
    if (phase_us < 0)
      phase_us = static_cast<int>(omav::config::parse_runtime(root).allocation.phase_ns / 1000) - lead_us;
    if (!scenario_name.empty()) {
      const omav::config::Scenario sc = omav::config::parse_scenario(root, scenario_name);
      const omav::ReferencePoint r0 = sc.reference->evaluate(0.0);
      x0.p_W_m = r0.p_W_m;
      x0.q_WB = r0.q_WB;
      x0.v_B_m_s = r0.q_WB.conjugate() * r0.v_W_m_s;
      x0.w_B_rad_s = r0.w_B_rad_s;
    }
  } catch (const std::exception& e) {
    std::cerr << "can_plant_emulator: " << e.what() << "\n";
    return 2;
  }
  const auto& p = cc.actuators;
  omav::sim::Plant plant(pp);
  if (scenario_name.empty() &&
      std::sscanf(start.c_str(), "%lf,%lf,%lf", &x0.p_W_m.x(), &x0.p_W_m.y(), &x0.p_W_m.z()) != 3) {
    std::cerr << "can_plant_emulator: --start: expected X,Y,Z\n";
    return 2;
  }
  plant.reset(x0);

  omav::drivers::socketcan::SocketCan can;
  omav::drivers::socketcan::SocketCanConfig sc;
  sc.iface = iface;
  sc.accept_type_ids[0] = dc::kEscRawCommand.id;
  sc.accept_type_ids[1] = dc::kActuatorArrayCommand.id;
  sc.n_accept = 2;
  sc.rcvbuf_bytes = 1 << 20;  // ride out scheduling stalls (1600 command frames/s)
  std::string err;
  if (!can.open(sc, &err)) {
    std::cerr << "can_plant_emulator: " << err << "\n";
    return 1;
  }
  omav::drivers::udp_state::UdpStateSender state_out;
  if (udp_out && !state_out.open(static_cast<std::uint16_t>(port), &err)) {
    std::cerr << "can_plant_emulator: " << err << "\n";
    return 1;
  }
  omav::emu::OdometryOut odometry_out;
  if (dds_out) {
    try {
      odometry_out.open(dds_cfg);
    } catch (const std::exception& e) {
      std::cerr << "can_plant_emulator: dds: " << e.what() << "\n";
      return 1;
    }
  }
  if (fifo > 0) {
    sched_param sp{};
    sp.sched_priority = fifo;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) std::cerr << "can_plant_emulator: SCHED_FIFO refused\n";
  }

  // SIGINT/SIGTERM: leave the loop, print the counters.
  if (!omav::runtime::install_shutdown_handlers()) {
    std::cerr << "can_plant_emulator: cannot install the SIGINT/SIGTERM handlers\n";
    return 1;
  }
  dc::Reassembler rx;
  Publisher pub{can};
  std::array<dc::CanFrame, omav::drivers::socketcan::SocketCan::kMaxBatch> rx_frames{};
  std::uint64_t rx_batches = 0;
  omav::hal::ActuatorCommand cmd;
  cmd.n_rotors = p.n_rotors;
  cmd.n_units = p.n_servos;
  cmd.armed = false;
  for (int u = 0; u < p.n_servos; ++u) cmd.tilt_rad[static_cast<std::size_t>(u)] = plant.tilt_rad()[static_cast<std::size_t>(u)];
  plant.set_command(cmd);

  const auto step_ns = static_cast<std::int64_t>(1e9 / pp.physics_rate_hz);
  const auto state_every = std::max<long>(1, std::lround(pp.physics_rate_hz / pp.state_rate_hz));
  const auto telem_every = std::max<long>(1, std::lround(pp.physics_rate_hz / telemetry_hz));
  const std::int64_t period_ns = step_ns * state_every;
  std::uint64_t raw_rx = 0, arr_rx = 0, bad_payload = 0, foreign = 0, states = 0, late_commands = 0,
                pending_overflow = 0, plant_jumps = 0;
  std::uint32_t seq = 0, injected_errors = 0;
  bool released = !wait_for_arm;
  long release_k = 0;
  // Commands take effect at their kernel receive time (frame stamp, CLOCK_MONOTONIC) — as
  // an ESC or servo acts when a command arrives — not at this loop's next wake-up: each
  // completed command transfer queues a snapshot of the whole command with its time, and the
  // physics steps (1/physics_rate) apply the snapshots due at each step's start.
  struct Timed {
    std::int64_t at_ns;
    omav::hal::ActuatorCommand cmd;
  };
  std::array<Timed, 64> pending{};
  std::size_t pend_head = 0, pend_n = 0;
  // esc.Status per ESC and actuator.Status per servo, queued for this wake-up's sendmmsg.
  auto publish_telemetry = [&](bool faulting) {
    std::uint8_t buf[dc::kMaxPayloadBytes];
    for (int r = 0; r < p.n_rotors; ++r) {
      const auto i = static_cast<std::size_t>(r);
      const int slot = p.esc_index[i];
      if (faulting && slot == silent_esc) continue;
      if (faulting && slot == esc_errors) ++injected_errors;
      dc::EscStatus st;
      const double w = plant.rotor_speed_rad_s()[i];
      st.error_count = slot == esc_errors ? injected_errors : 0;
      st.voltage_V = 16.0f;
      st.current_A = static_cast<float>(2e-5 * w * w);
      st.temperature_K = 310.0f;
      st.rpm = static_cast<std::int32_t>(std::lround(w * 60.0 / (2 * M_PI))) * p.direction[i];
      st.power_rating_pct = static_cast<std::uint8_t>(std::min(100.0, 100.0 * w / p.speed_max_rad_s));
      st.esc_index = static_cast<std::uint8_t>(slot);
      pub.publish(dc::kEscStatus, static_cast<std::uint8_t>(esc_node_base + slot), buf, dc::encode(st, buf, sizeof buf));
    }
    for (int u = 0; u < p.n_servos; ++u) {
      const auto i = static_cast<std::size_t>(u);
      dc::ActuatorStatus st;
      st.actuator_id = static_cast<std::uint8_t>(p.actuator_id[i]);
      st.position = static_cast<float>(p.servo_sign[i] * plant.tilt_rad()[i] + p.servo_offset_rad[i]);
      st.speed = static_cast<float>(p.servo_sign[i] * plant.tilt_rate_rad_s()[i]);
      st.force = 0.0f;
      st.power_rating_pct = 127;
      pub.publish(dc::kActuatorStatus, static_cast<std::uint8_t>(servo_node_base + u), buf, dc::encode(st, buf, sizeof buf));
    }
  };
  const std::int64_t t0 = monotonic_ns();
  // The plant's time on CLOCK_MONOTONIC: the state it holds is the state at plant_ns. Until
  // released (--wait-for-arm) the plant is frozen and plant_ns follows the wake-ups.
  // Wake-ups on a grid of state periods, phased (--phase-us) so that each state sample reaches
  // omav_fc shortly before its allocation tick reads it: (allocation phase − lead) mod period
  // on CLOCK_MONOTONIC, where omav_fc's ticks lie (its time base starts on a 10 ms boundary).
  const std::int64_t phase_ns =
      ((static_cast<std::int64_t>(phase_us) * 1000 % period_ns) + period_ns) % period_ns;
  std::int64_t next = (t0 / period_ns + 1) * period_ns + phase_ns;
  std::int64_t plant_ns = next;
  long k = 0;  // physics steps taken
  // Per wake-up (200 Hz): drain the bus (recvmmsg batches), step the physics from plant_ns up
  // to this wake-up's scheduled time applying each command at its receive time, send the
  // state of that instant stamped with it, telemetry every telem_every steps (one sendmmsg).
  // Few syscalls per wake-up matter under User-Mode Linux, where each one is a host round
  // trip. A wake-up more than 200 ms late (the guest not scheduled) jumps the plant's time.
  for (;;) {
    if (duration > 0 && static_cast<double>(next - t0) * 1e-9 >= duration) break;
    if (omav::runtime::shutdown_requested()) break;
    // 1. Commands: one recvmmsg per batch of frames.
    std::size_t n_rx = 0;
    std::size_t i_rx = 0;
    for (;;) {
      if (i_rx == n_rx) {
        if (n_rx != 0 && n_rx < rx_frames.size()) break;  // the last batch drained the queue
        n_rx = can.try_receive_batch(rx_frames.data(), rx_frames.size());
        i_rx = 0;
        ++rx_batches;
        if (n_rx == 0) break;
      }
      const dc::CanFrame& f = rx_frames[i_rx++];
      dc::RxTransfer tr;
      if (!rx.accept(f, f.stamp_ns, tr)) continue;
      if (tr.source_node != p.node_id) {
        ++foreign;
        continue;
      }
      if (tr.type->id == dc::kEscRawCommand.id) {
        dc::RawCommand m;
        if (!dc::decode(tr.payload, tr.length, m) || m.n != p.n_esc_slots) {
          ++bad_payload;
          continue;
        }
        ++raw_rx;
        bool any = false;
        for (int r = 0; r < p.n_rotors; ++r) {
          const auto i = static_cast<std::size_t>(r);
          const int raw = m.cmd[static_cast<std::size_t>(p.esc_index[i])] * p.direction[i];
          any = any || raw != 0;
          cmd.rotor_speed_rad_s[i] = raw <= 0 ? 0.0 : omav::drivers::can_hal::speed_for_raw(p, raw);
        }
        cmd.armed = any;
        if (any && !released) {  // take-off: the plant starts at this command's arrival
          released = true;
          release_k = k;
          plant_ns = f.stamp_ns;
        }
      } else if (tr.type->id == dc::kActuatorArrayCommand.id) {
        dc::ArrayCommand m;
        if (!dc::decode(tr.payload, tr.length, m)) {
          ++bad_payload;
          continue;
        }
        ++arr_rx;
        for (int j = 0; j < m.n; ++j) {
          const auto& c = m.commands[static_cast<std::size_t>(j)];
          for (int u = 0; u < p.n_servos; ++u) {
            const auto i = static_cast<std::size_t>(u);
            if (p.actuator_id[i] == c.actuator_id && c.command_type == 1 && std::isfinite(c.command_value))
              cmd.tilt_rad[i] = (static_cast<double>(c.command_value) - p.servo_offset_rad[i]) * p.servo_sign[i];
          }
        }
      } else {
        continue;
      }
      if (!released) {
        plant.set_command(cmd);
        continue;
      }
      if (f.stamp_ns < plant_ns) ++late_commands;  // arrived before the plant's time: next step
      if (pend_n == pending.size()) {  // full (a stall): the oldest snapshot is superseded
        ++pending_overflow;
        pend_head = (pend_head + 1) % pending.size();
        --pend_n;
      }
      pending[(pend_head + pend_n) % pending.size()] = Timed{f.stamp_ns, cmd};
      ++pend_n;
    }
    // 2. Physics up to this wake-up's scheduled time, with telemetry at its own rate.
    if (!released) {
      plant_ns = next;
    } else {
      if (next - plant_ns > 200'000'000) {  // the guest was not scheduled: do not replay it
        ++plant_jumps;
        plant_ns = next - period_ns;
      }
    }
    while (released ? plant_ns + step_ns <= next : false) {
      while (pend_n > 0 && pending[pend_head].at_ns <= plant_ns) {
        plant.set_command(pending[pend_head].cmd);
        pend_head = (pend_head + 1) % pending.size();
        --pend_n;
      }
      plant.step();
      plant_ns += step_ns;
      ++k;
      if (k % telem_every == 0)  // --fault-at counts from take-off with --wait-for-arm
        publish_telemetry(static_cast<double>(k - release_k) / pp.physics_rate_hz >= fault_at);
    }
    // Before take-off (plant frozen) the ESCs and servos report at the same rate.
    if (!released && (seq % static_cast<std::uint32_t>(std::max<long>(1, telem_every / state_every))) == 0)
      publish_telemetry(false);
    pub.flush();  // this wake-up's telemetry: one sendmmsg
    // 3. State to omav_fc: the state at plant_ns, stamped with it (UDP packet and/or odometry).
    {
      omav::hal::StateMeasurement m = plant.measure();
      m.stamp_ns = plant_ns;
      m.seq = ++seq;
      if (udp_out && state_out.send(m)) ++states;
      if (dds_out) odometry_out.publish(m.x, plant_ns);
    }
    if (seq % 20 == 0) can.service();  // link check at 10 Hz (two ioctls): a flap heals fast
    // 4. Real time: sleep to the next grid point (one clock read per wake-up: under
    // User-Mode Linux every clock_gettime is a syscall).
    next += period_ns;
    const std::int64_t now = monotonic_ns();
    if (next > now) {
      omav::runtime::sleep_until_ns(next);  // a signal ends the run at the next wake-up
    } else {
      next += (now - next) / period_ns * period_ns;  // late: the latest grid point not after now
    }
  }
  const auto& c = rx.counters();
  const auto& x = plant.state();
  std::printf("emulator: wall_s=%.2f plant_s=%.2f ", static_cast<double>(monotonic_ns() - t0) * 1e-9, plant.time_s());
  std::printf("emulator: kernel_drops=%llu rx_frames=%llu sock_rx=%llu sock_errors=%llu raw_commands=%llu array_commands=%llu bad_payloads=%llu foreign=%llu states_sent=%llu "
              "late_commands=%llu pending_overflow=%llu plant_jumps=%llu phase_us=%d "
              "telemetry_frames=%llu telemetry_dropped=%llu telemetry_transfers=%llu telemetry_batches=%llu rx_batches=%llu crc_errors=%llu toggle_errors=%llu malformed=%llu "
              "odometry_published=%llu odometry_errors=%llu odometry_readers=%u final_p_W=%.3f,%.3f,%.3f\n",
              static_cast<unsigned long long>(can.counters().rx_kernel_drops.load()),
              static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(can.counters().rx_frames.load()),
              static_cast<unsigned long long>(can.counters().rx_errors.load()),
              static_cast<unsigned long long>(raw_rx), static_cast<unsigned long long>(arr_rx),
              static_cast<unsigned long long>(bad_payload), static_cast<unsigned long long>(foreign),
              static_cast<unsigned long long>(states), static_cast<unsigned long long>(late_commands),
              static_cast<unsigned long long>(pending_overflow), static_cast<unsigned long long>(plant_jumps), phase_us,
              static_cast<unsigned long long>(pub.frames),
              static_cast<unsigned long long>(pub.dropped), static_cast<unsigned long long>(pub.transfers),
              static_cast<unsigned long long>(pub.batches), static_cast<unsigned long long>(rx_batches),
              static_cast<unsigned long long>(c.crc_errors),
              static_cast<unsigned long long>(c.toggle_errors), static_cast<unsigned long long>(c.malformed),
              static_cast<unsigned long long>(odometry_out.published()),
              static_cast<unsigned long long>(odometry_out.errors()), odometry_out.matched(), x.p_W_m.x(), x.p_W_m.y(),
              x.p_W_m.z());
  return 0;
}
