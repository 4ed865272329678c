// omav_can: DroneCAN bus tool for bringing up a vehicle, in the spirit of can-utils.
//   omav_can encode TYPE [--node N] [--priority P] [--tid T] VALUES...   frames, one per line
//   omav_can decode [--timeout-ms MS]          candump -L / cansend lines on stdin -> transfers
//   omav_can monitor IFACE [--duration S] [--quiet] [--timeout-ms MS]   live decode + rates
//                                                     (SIGINT/SIGTERM: summary, exit 0)
// Errors (CRC, toggle, malformed, ...) are reported as "error: ..." lines, never fatal.
#include <CLI/CLI.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "app/omav_can/can_text.hpp"
#include "drivers/dronecan/transfer.hpp"
#include "drivers/socketcan/socketcan.hpp"

namespace dc = omav::drivers::dronecan;
namespace tool = omav::can_tool;

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

int run_encode(const std::string& type, int node, int prio, int tid, const std::vector<std::string>& values) {
  const dc::DataType* t = nullptr;
  std::vector<std::uint8_t> payload;
  try {
    payload = tool::encode_values(type, values, &t);
  } catch (const std::invalid_argument& e) {
    std::cerr << "omav_can encode: " << e.what() << "\n";
    return 2;
  }
  dc::CanFrame frames[dc::kMaxFramesPerTransfer];
  const dc::TransferHeader h{t, static_cast<std::uint8_t>(prio), static_cast<std::uint8_t>(node),
                             static_cast<std::uint8_t>(tid)};
  const std::size_t n = dc::make_frames(h, payload.data(), payload.size(), 0, frames, dc::kMaxFramesPerTransfer);
  if (n == 0) {
    std::cerr << "omav_can encode: cannot frame this transfer\n";
    return 2;
  }
  for (std::size_t i = 0; i < n; ++i) std::cout << tool::format_frame(frames[i]) << "\n";
  return 0;
}

void report(dc::Reassembler& rx, const dc::CanFrame& f, std::int64_t now_ns, const std::string& prefix,
            std::uint64_t* bad_payloads, std::map<std::pair<int, int>, std::uint64_t>* per_subject) {
  const dc::RxCounters before = rx.counters();
  dc::RxTransfer t;
  const bool done = rx.accept(f, now_ns, t);
  for (const auto& c : tool::counter_changes(before, rx.counters()))
    std::cout << prefix << "error: " << c << " id=" << tool::format_frame(f).substr(0, 8) << "\n";
  if (!done) return;
  bool ok = false;
  const std::string s = tool::describe_transfer(t, &ok);
  if (!ok) ++*bad_payloads;
  if (per_subject != nullptr) ++(*per_subject)[{t.type->id, t.source_node}];
  if (!prefix.empty() && prefix == "-") return;  // quiet
  std::cout << prefix << s << "\n";
}

int run_decode(int timeout_ms) {
  dc::Reassembler rx(static_cast<std::int64_t>(timeout_ms) * 1'000'000);
  std::string line;
  std::uint64_t lineno = 0, bad_lines = 0, bad_payloads = 0;
  while (std::getline(std::cin, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    std::string why;
    const auto p = tool::parse_frame_line(line, &why);
    if (!p) {
      ++bad_lines;
      std::cout << "error: line " << lineno << ": " << why << "\n";
      continue;
    }
    // Without timestamps, lines are taken as 1 ms apart.
    const std::int64_t now = p->has_time ? p->time_ns : static_cast<std::int64_t>(lineno) * 1'000'000;
    dc::CanFrame f = p->frame;
    f.stamp_ns = now;
    report(rx, f, now, "", &bad_payloads, nullptr);
  }
  std::cerr << "omav_can decode: lines=" << lineno << " unparsed=" << bad_lines
            << " malformed_payloads=" << bad_payloads << " " << tool::format_counters(rx.counters()) << "\n";
  return 0;
}

int run_monitor(const std::string& iface, double duration_s, bool quiet, int timeout_ms) {
  omav::drivers::socketcan::SocketCan can;
  omav::drivers::socketcan::SocketCanConfig cfg;
  cfg.iface = iface;
  std::string err;
  if (!can.open(cfg, &err)) {
    std::cerr << "omav_can monitor: " << err << "\n";
    return 1;
  }
  dc::Reassembler rx(static_cast<std::int64_t>(timeout_ms) * 1'000'000);
  std::map<std::pair<int, int>, std::uint64_t> counts, last;
  std::uint64_t bad_payloads = 0;
  using clk = std::chrono::steady_clock;
  const auto t0 = clk::now();
  auto next_rate = t0 + std::chrono::seconds(1);
  std::signal(SIGINT, on_signal);  // Ctrl-C / kill: print the summary and exit 0
  std::signal(SIGTERM, on_signal);
  while (g_stop == 0) {
    const auto now = clk::now();
    if (duration_s > 0 && now - t0 >= std::chrono::duration<double>(duration_s)) break;
    if (can.wait_readable(100)) {
      dc::CanFrame f;
      while (can.try_receive(f)) report(rx, f, f.stamp_ns, quiet ? "-" : "", &bad_payloads, &counts);
    }
    can.service();
    if (clk::now() >= next_rate) {
      std::cout << "rates:";
      for (const auto& [k, v] : counts)
        std::cout << " " << tool::type_name(static_cast<std::uint16_t>(k.first)) << "@" << k.second << "="
                  << (v - last[k]) << "/s";
      std::cout << (can.link_up() ? "" : " LINK-DOWN") << "\n" << std::flush;
      last = counts;
      next_rate += std::chrono::seconds(1);
    }
  }
  const auto& c = can.counters();
  std::cerr << "omav_can monitor: rx_frames=" << c.rx_frames << " error_frames=" << c.error_frames
            << " kernel_drops=" << c.rx_kernel_drops << " link_down=" << c.link_down_events
            << " reopens=" << c.reopens << " malformed_payloads=" << bad_payloads << " "
            << tool::format_counters(rx.counters()) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"omav_can: DroneCAN (UAVCAN v0) bus tool"};
  app.require_subcommand(1);

  auto* enc = app.add_subcommand("encode", "Print the frames of one transfer (cansend format)");
  std::string type;
  int node = 1, prio = 16, tid = 0;
  std::vector<std::string> values;
  enc->add_option("TYPE", type, "esc-raw | actuator-array | node-status | esc-status | actuator-status")->required();
  enc->add_option("--node", node, "source node id")->check(CLI::Range(1, 127));
  enc->add_option("--priority", prio, "priority 0 (highest) .. 31")->check(CLI::Range(0, 31));
  enc->add_option("--tid", tid, "transfer id")->check(CLI::Range(0, 31));
  enc->add_option("VALUES", values,
                  "esc-raw: integers; actuator-array: ID:TYPE:VALUE; node-status: UPTIME HEALTH MODE VENDOR; "
                  "esc-status/actuator-status: field=value");

  auto* dec = app.add_subcommand("decode", "Decode candump -L or cansend lines from stdin");
  int timeout_ms = 100;
  dec->add_option("--timeout-ms", timeout_ms, "transfer timeout")->check(CLI::Range(1, 100000));

  auto* mon = app.add_subcommand("monitor", "Decode a live interface with per-subject rates");
  std::string iface;
  double duration = 0;
  bool quiet = false;
  mon->add_option("IFACE", iface, "CAN interface")->required();
  mon->add_option("--duration", duration, "stop after S seconds (0: run until killed)");
  mon->add_flag("--quiet", quiet, "print rates and errors only");
  int mon_timeout_ms = 100;
  mon->add_option("--timeout-ms", mon_timeout_ms, "transfer timeout")->check(CLI::Range(1, 100000));

  CLI11_PARSE(app, argc, argv);
  if (enc->parsed()) return run_encode(type, node, prio, tid, values);
  if (dec->parsed()) return run_decode(timeout_ms);
  return run_monitor(iface, duration, quiet, mon_timeout_ms);
}
