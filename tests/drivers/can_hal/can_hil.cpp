// HIL (a) helper for issue 6: the CAN HAL sends at 200 Hz on a real kernel CAN stack; a
// candump -L capture of the bus is then checked against the commanded values.
//   can_hil send  CONFIG IFACE SECONDS FIFO_PRIO   -> prints "ticks=N ..." (sender stats)
//   can_hil check CONFIG LOG TICKS                 -> exit 0 iff every tick decodes right
// The command of tick k is a deterministic function of k (command_for), so the checker
// recomputes what was commanded. The checker maps rotor speed -> raw with its own copy of
// the specified linear map (not the HAL's function) and also converts raw back to speed.
#include <net/if.h>
#include <netinet/in.h>
#include <pthread.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "app/config/can_config.hpp"
#include "app/omav_can/can_text.hpp"
#include "drivers/can_hal/can_actuator_output.hpp"
#include "drivers/can_hal/can_hal.hpp"
#include "drivers/dronecan/can_id.hpp"
#include "drivers/dronecan/messages.hpp"
#include "drivers/dronecan/reassembler.hpp"
#include "drivers/socketcan/socketcan.hpp"

namespace dc = omav::drivers::dronecan;
namespace ch = omav::drivers::can_hal;

namespace {

constexpr double kRateHz = 200.0;
constexpr std::int64_t kPeriodNs = 5'000'000;

omav::hal::ActuatorCommand command_for(long k, const ch::CanActuatorParams& p) {
  omav::hal::ActuatorCommand c;
  const double t = static_cast<double>(k) / kRateHz;
  c.armed = true;
  c.n_rotors = p.n_rotors;
  c.n_units = p.n_servos;
  for (int r = 0; r < p.n_rotors; ++r)
    c.rotor_speed_rad_s[static_cast<std::size_t>(r)] = 450.0 + 350.0 * std::sin(2 * M_PI * (0.5 * t + r / 12.0));
  for (int u = 0; u < p.n_servos; ++u)
    c.tilt_rad[static_cast<std::size_t>(u)] = 1.2 * std::sin(2 * M_PI * (0.3 * t + u / 6.0));
  return c;
}

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct MonoClock : omav::hal::Clock {
  std::int64_t now_ns() const noexcept override { return mono_ns(); }
};

int send(const ch::CanActuatorParams& cfg, const std::string& iface, double seconds, int fifo) {
  ch::CanActuatorParams p = cfg;
  p.iface = iface;
  omav::drivers::socketcan::SocketCan can;
  omav::drivers::socketcan::SocketCanConfig sc;
  sc.iface = iface;
  sc.sndbuf_bytes = p.sndbuf_bytes;
  std::string err;
  if (!can.open(sc, &err)) {
    std::cerr << "can_hil send: " << err << "\n";
    return 2;
  }
  if (fifo > 0) {
    sched_param sp{};
    sp.sched_priority = fifo;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) std::cerr << "can_hil send: SCHED_FIFO refused\n";
  }
  ch::SocketCanSink sink(can);
  MonoClock clk;
  ch::CanActuatorOutput out(p, sink, clk, nullptr);
  const long ticks = std::lround(seconds * kRateHz);
  std::int64_t next = mono_ns() + kPeriodNs;
  std::int64_t max_late_ns = 0;
  long ok = 0, dropped = 0, bus = 0;
  std::vector<std::int64_t> write_ns;
  write_ns.reserve(static_cast<std::size_t>(ticks));
  const std::int64_t t0 = mono_ns();
  for (long k = 0; k < ticks; ++k) {
    timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    const std::int64_t a = mono_ns();
    max_late_ns = std::max(max_late_ns, a - next);
    const auto st = out.write(command_for(k, p));
    write_ns.push_back(mono_ns() - a);
    ok += st == omav::hal::OutputStatus::kOk;
    dropped += st == omav::hal::OutputStatus::kDropped;
    bus += st == omav::hal::OutputStatus::kBusError;
    next += kPeriodNs;
  }
  const double dur = static_cast<double>(mono_ns() - t0) * 1e-9;
  std::sort(write_ns.begin(), write_ns.end());
  const auto pct = [&](double q) {
    return static_cast<double>(write_ns[static_cast<std::size_t>(q * static_cast<double>(write_ns.size() - 1))]) * 1e-3;
  };
  const auto& c = can.counters();
  std::printf("ticks=%ld ok=%ld dropped=%ld bus_error=%ld seconds=%.3f rate_hz=%.1f frames=%llu "
              "tx_full=%llu tx_down=%llu max_late_us=%.0f write_us_p50=%.0f p99=%.0f max=%.0f\n",
              ticks, ok, dropped, bus, dur, static_cast<double>(ticks) / dur,
              static_cast<unsigned long long>(c.tx_frames.load()),
              static_cast<unsigned long long>(c.tx_dropped_full.load()),
              static_cast<unsigned long long>(c.tx_dropped_down.load()), static_cast<double>(max_late_ns) * 1e-3,
              pct(0.5), pct(0.99), pct(1.0));
  return ok == ticks ? 0 : 1;
}

// flood: other traffic (cangen) shares the bus; frames not from our node are counted as
// foreign and skipped (as a kernel filter would), everything of ours must still decode.
int check(const ch::CanActuatorParams& p, const std::string& log, long ticks, bool flood) {
  std::ifstream in(log);
  if (!in) {
    std::cerr << "can_hil check: cannot read " << log << "\n";
    return 2;
  }
  dc::Reassembler rx(1'000'000'000);
  long k_raw = 0, k_arr = 0, n_raw = 0, n_arr = 0, frames = 0, bad = 0, lines = 0, foreign = 0;
  std::int64_t first_ns = 0, last_ns = 0, prev_raw_ns = 0, max_gap_ns = 0;
  double max_speed_err = 0, max_tilt_err = 0;
  std::string line;
  while (std::getline(in, line)) {
    ++lines;
    std::string why;
    const auto pl = omav::can_tool::parse_frame_line(line, &why);
    if (!pl) {
      std::cerr << "can_hil check: line " << lines << ": " << why << "\n";
      ++bad;
      continue;
    }
    ++frames;
    if (first_ns == 0) first_ns = pl->time_ns;
    last_ns = pl->time_ns;
    const auto fid = dc::parse_id(pl->frame.id);
    if (fid.service || fid.source_node != p.node_id) {
      ++foreign;
      if (!flood) ++bad;
      continue;
    }
    dc::RxTransfer t;
    if (!rx.accept(pl->frame, pl->time_ns, t)) continue;
    if (t.source_node != p.node_id) ++bad;
    if (t.type->id == dc::kEscRawCommand.id) {
      // Re-synchronise on the transfer id after lost transfers (fewer than 32 in a row).
      k_raw += (t.transfer_id - (k_raw & 31)) & 31;
      dc::RawCommand m;
      if (!dc::decode(t.payload, t.length, m) || m.n != p.n_esc_slots || t.priority != p.esc_priority) {
        if (bad < 10) std::cerr << "tick " << k_raw << ": bad RawCommand transfer\n";
        ++bad;
      } else {
        const auto cmd = command_for(k_raw, p);
        for (int r = 0; r < p.n_rotors; ++r) {
          const double w = cmd.rotor_speed_rad_s[static_cast<std::size_t>(r)];
          // Specified map: 0 for w <= 0, else linear (speed_min, raw_min)..(speed_max, raw_max), clamped.
          const double x = std::clamp((w - p.speed_min_rad_s) / (p.speed_max_rad_s - p.speed_min_rad_s), 0.0, 1.0);
          const long expect = w <= 0 ? 0 : std::lround(p.raw_min + x * (p.raw_max - p.raw_min));
          const int got = m.cmd[static_cast<std::size_t>(p.esc_index[static_cast<std::size_t>(r)])] *
                          p.direction[static_cast<std::size_t>(r)];
          const double w_back = got == 0 ? 0.0
                                         : p.speed_min_rad_s + (got - p.raw_min) * (p.speed_max_rad_s - p.speed_min_rad_s) /
                                                                   (p.raw_max - p.raw_min);
          max_speed_err = std::max(max_speed_err, std::fabs(w_back - std::clamp(w, p.speed_min_rad_s, p.speed_max_rad_s)));
          if (got != expect) {
            if (bad < 10) std::cerr << "tick " << k_raw << " rotor " << r << ": raw " << got << " != " << expect << "\n";
            ++bad;
          }
        }
      }
      if (n_raw > 0) max_gap_ns = std::max(max_gap_ns, t.stamp_ns - prev_raw_ns);
      prev_raw_ns = t.stamp_ns;
      ++k_raw;
      ++n_raw;
    } else if (t.type->id == dc::kActuatorArrayCommand.id) {
      k_arr += (t.transfer_id - (k_arr & 31)) & 31;
      dc::ArrayCommand m;
      if (!dc::decode(t.payload, t.length, m) || m.n != p.n_servos) {
        if (bad < 10) std::cerr << "tick " << k_arr << ": bad ArrayCommand transfer\n";
        ++bad;
      } else {
        const auto cmd = command_for(k_arr, p);
        for (int u = 0; u < p.n_servos; ++u) {
          const auto& c = m.commands[static_cast<std::size_t>(u)];
          const double expect = p.servo_sign[static_cast<std::size_t>(u)] * cmd.tilt_rad[static_cast<std::size_t>(u)] +
                                p.servo_offset_rad[static_cast<std::size_t>(u)];
          const double err = std::fabs(static_cast<double>(c.command_value) - expect);
          max_tilt_err = std::max(max_tilt_err, err);
          // float16 has an 11-bit significand: |error| <= 2^-11 * |value| (+ subnormal floor).
          if (c.actuator_id != p.actuator_id[static_cast<std::size_t>(u)] || c.command_type != 1 ||
              err > std::ldexp(std::fabs(expect), -11) + 1e-7) {
            if (bad < 10) std::cerr << "tick " << k_arr << " servo " << u << ": " << c.command_value << " != " << expect << "\n";
            ++bad;
          }
        }
      }
      ++k_arr;
      ++n_arr;
    }
  }
  const auto& c = rx.counters();
  const double dur = static_cast<double>(last_ns - first_ns) * 1e-9;
  const long lost_raw = ticks - n_raw, lost_arr = ticks - n_arr;
  std::printf("foreign_frames=%ld ", foreign);
  std::printf("captured_frames=%ld transfers=%llu raw_commands=%ld array_commands=%ld expected=%ld lost_raw=%ld "
              "lost_array=%ld crc_errors=%llu toggle_errors=%llu malformed=%llu tid_gaps=%llu no_session=%llu mismatches=%ld "
              "capture_s=%.3f frames_per_s=%.0f transfers_per_s=%.1f max_raw_gap_ms=%.2f "
              "max_speed_err_rad_s=%.4f max_tilt_err_rad=%.6f\n",
              frames, static_cast<unsigned long long>(c.transfers), n_raw, n_arr, ticks, lost_raw, lost_arr,
              static_cast<unsigned long long>(c.crc_errors), static_cast<unsigned long long>(c.toggle_errors),
              static_cast<unsigned long long>(c.malformed), static_cast<unsigned long long>(c.tid_gaps),
              static_cast<unsigned long long>(c.no_session), bad, dur,
              dur > 0 ? static_cast<double>(frames) / dur : 0.0, dur > 0 ? static_cast<double>(n_raw) / dur : 0.0,
              static_cast<double>(max_gap_ns) * 1e-6, max_speed_err, max_tilt_err);
  const bool pass = bad == 0 && lost_raw == 0 && lost_arr == 0 && c.crc_errors == 0 && c.toggle_errors == 0 &&
                    c.malformed == 0 && c.missed_start == 0 && c.no_session == 0;
  std::printf("%s\n", pass ? "PASS" : "FAIL");
  return pass ? 0 : 1;
}

// Closed telemetry loop against can_plant_emulator: the CAN HAL (CanHal bundle with its
// receive thread) commands at 200 Hz; the emulator's esc/actuator Status must keep the health
// OK after a warm-up and the reported tilt must track the commanded one; with an ESC made
// silent by the emulator at fault_at, the health must report exactly that ESC and write()
// must return kBusError (the runtime's failsafe input) until the end.
int loop(const omav::config::CanConfig& cfg, const std::string& iface, double seconds, int fifo, int silent_slot,
         double fault_at) {
  ch::CanActuatorParams p = cfg.actuators;
  p.iface = iface;
  MonoClock clk;
  ch::CanHal hal;
  std::string err, warn;
  const int rx_prio = std::getenv("OMAV_RX_FIFO") ? std::atoi(std::getenv("OMAV_RX_FIFO")) : cfg.rx_fifo_priority;
  if (!hal.open(p, rx_prio, clk, &err, &warn)) {
    std::cerr << "can_hil loop: " << err << "\n";
    return 2;
  }
  if (!warn.empty()) std::cerr << "can_hil loop: " << warn << "\n";
  if (fifo > 0) {
    sched_param sp{};
    sp.sched_priority = fifo;
    (void)pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  }
  const long ticks = std::lround(seconds * kRateHz);
  const double warmup_s = 1.0, settle_s = 0.5;
  long healthy_before = 0, checked_before = 0, faulted_after = 0, checked_after = 0, wrong_fault = 0, bus_after = 0;
  double max_tilt_err = 0;
  std::int64_t next = mono_ns() + kPeriodNs;
  const std::int64_t t0 = mono_ns();
  for (long k = 0; k < ticks; ++k) {
    timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    next += kPeriodNs;
    auto c = command_for(k, p);
    for (int u = 0; u < p.n_servos; ++u)  // slow tilts: within the servo rate limit
      c.tilt_rad[static_cast<std::size_t>(u)] = 0.5 * std::sin(2 * M_PI * (0.2 * static_cast<double>(k) / kRateHz + u / 6.0));
    const auto st = hal.output().write(c);
    const double t = static_cast<double>(mono_ns() - t0) * 1e-9;
    const auto h = hal.health(mono_ns());
    const bool before = silent_slot < 0 || t < fault_at;
    if (t > warmup_s && before) {
      ++checked_before;
      healthy_before += h.ok;
      if (h.ok) max_tilt_err = std::max(max_tilt_err, h.max_tilt_error_rad);
    }
    if (silent_slot >= 0 && t > fault_at + settle_s) {
      ++checked_after;
      faulted_after += (h.faults & ch::kEscSilent) != 0 && h.escs_silent == 1;
      wrong_fault += (h.faults & ~static_cast<std::uint32_t>(ch::kEscSilent)) != 0;
      bus_after += st == omav::hal::OutputStatus::kBusError;
    }
  }
  const auto rx = hal.rx();
  const auto e0 = hal.telemetry().esc(0);
  std::printf("loop: wall_s=%.2f\n", static_cast<double>(mono_ns() - t0) * 1e-9);
  std::printf("loop: ticks=%ld healthy_before=%ld/%ld faulted_after=%ld/%ld wrong_faults=%ld bus_error_after=%ld "
              "max_tilt_err_rad=%.3f rx_frames=%llu rx_transfers=%llu crc=%llu toggle=%llu malformed=%llu "
              "esc0_rpm=%d transfers_sent=%llu transfers_dropped=%llu tx_full=%llu tx_down=%llu\n",
              ticks, healthy_before, checked_before, faulted_after, checked_after, wrong_fault, bus_after,
              max_tilt_err, static_cast<unsigned long long>(rx.frames), static_cast<unsigned long long>(rx.transfers),
              static_cast<unsigned long long>(rx.crc_errors), static_cast<unsigned long long>(rx.toggle_errors),
              static_cast<unsigned long long>(rx.malformed), e0.rpm,
              static_cast<unsigned long long>(hal.output().counters().transfers_sent.load()),
              static_cast<unsigned long long>(hal.output().counters().transfers_dropped.load()),
              static_cast<unsigned long long>(hal.socket().counters().tx_dropped_full.load()),
              static_cast<unsigned long long>(hal.socket().counters().tx_dropped_down.load()));
  // Healthy (allowing 2 % of ticks for scheduling hiccups under UML), tilt tracked within the
  // servo lag (0.5 rad·2π·0.2 Hz ≈ 0.63 rad/s · ~40 ms lag + telemetry age ≈ 0.1 rad).
  bool pass = checked_before > 0 && healthy_before >= checked_before * 98 / 100 && max_tilt_err < 0.15 &&
              rx.crc_errors == 0 && rx.toggle_errors == 0;
  if (silent_slot >= 0) pass = pass && checked_after > 0 && faulted_after == checked_after && wrong_fault == 0 &&
                               bus_after == checked_after;
  std::printf("%s\n", pass ? "PASS" : "FAIL");
  hal.close();
  return pass ? 0 : 1;
}

}  // namespace

// flap IFACE SECONDS: the interface down for SECONDS, then up again, from one process (two
// SIOCSIFFLAGS ioctls around a nanosleep), so the outage lasts what was asked even where
// starting a process takes long (`ip` under a loaded User-Mode Linux guest: 0.3-0.8 s).
int flap(const char* iface, double seconds) {
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (s < 0) {
    std::perror("flap: socket");
    return 1;
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, iface, IFNAMSIZ - 1);
  if (::ioctl(s, SIOCGIFFLAGS, &ifr) < 0) {
    std::perror("flap: SIOCGIFFLAGS");
    ::close(s);
    return 1;
  }
  const short up_flags = ifr.ifr_flags;
  auto now = [] {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  ifr.ifr_flags = static_cast<short>(up_flags & ~IFF_UP);
  if (::ioctl(s, SIOCSIFFLAGS, &ifr) < 0) {
    std::perror("flap: down");
    ::close(s);
    return 1;
  }
  const double t_down = now();
  timespec d{static_cast<time_t>(seconds), static_cast<long>((seconds - std::floor(seconds)) * 1e9)};
  nanosleep(&d, nullptr);
  ifr.ifr_flags = static_cast<short>(up_flags | IFF_UP);
  const int rc = ::ioctl(s, SIOCSIFFLAGS, &ifr);
  const double t_up = now();
  ::close(s);
  if (rc < 0) {
    std::perror("flap: up");
    return 1;
  }
  std::printf("flap: down_s=%.3f\n", t_up - t_down);
  return 0;
}

int main(int argc, char** argv) {
  try {
    if (argc == 4 && std::string(argv[1]) == "flap") return flap(argv[2], std::atof(argv[3]));
    if (argc == 6 && std::string(argv[1]) == "send") {
      const auto cfg = omav::config::parse_can(omav::config::YamlNode::load_file(argv[2]));
      return send(cfg.actuators, argv[3], std::atof(argv[4]), std::atoi(argv[5]));
    }
    if ((argc == 5 || argc == 6) && std::string(argv[1]) == "check") {
      const auto cfg = omav::config::parse_can(omav::config::YamlNode::load_file(argv[2]));
      return check(cfg.actuators, argv[3], std::atol(argv[4]), argc == 6 && std::string(argv[5]) == "flood");
    }
    if ((argc == 6 || argc == 8) && std::string(argv[1]) == "loop") {
      const auto cfg = omav::config::parse_can(omav::config::YamlNode::load_file(argv[2]));
      return loop(cfg, argv[3], std::atof(argv[4]), std::atoi(argv[5]), argc == 8 ? std::atoi(argv[6]) : -1,
                  argc == 8 ? std::atof(argv[7]) : 0.0);
    }
  } catch (const std::exception& e) {
    std::cerr << "can_hil: " << e.what() << "\n";
    return 2;
  }
  std::cerr << "usage: can_hil send CONFIG IFACE SECONDS FIFO_PRIO | can_hil check CONFIG LOG TICKS |\n"
               "       can_hil loop CONFIG IFACE SECONDS FIFO_PRIO [SILENT_ESC_SLOT FAULT_AT_S]\n";
  return 2;
}
