#!/usr/bin/env python3
"""Assertions of tests/drivers/can_hal/hil_closed_loop.sh on the files the flight wrote.
Usage: hil_closed_loop_check.py MODE OUTDIR SECONDS RMSE_TOL FAULT_AT VCAN_RC
Prints the measured figures, exits 1 on any failed check."""
import json, math, os, re, sys

mode, out, secs, tol, fault_at, vrc = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6])
fails = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        fails.append(what)


def load(p):
    try:
        with open(p) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        check(False, "read %s: %s" % (p, e))
        sys.exit(1)


def rmse3(m):
    r = m["position_rmse_m"]
    return math.sqrt(r["x"] ** 2 + r["y"] ** 2 + r["z"] ** 2)


check(vrc == 0, "vcan-run / omav_fc exit code %d == 0" % vrc)
rt = load(out + "/fc/runtime.json")
met = load(out + "/fc/metrics.json")
fc_txt = open(out + "/fc.txt").read()
emu_txt = open(out + "/emulator.txt").read()
can = rt.get("can", {})
alloc = rt["threads"]["alloc"]
fs = rt["failsafe"]
flight_s = rt["flight_s"]
rate_hz = alloc["cycles"] / max(1e-9, flight_s + 0.2)  # warm-up 0.2 s + flight (approx.)
emu = dict(re.findall(r"(\w+)=([-\w.,]+)", emu_txt))
print("measured: flight_s=%.2f alloc cycles=%d (%.1f Hz) overruns=%d missed_periods=%d wake p99=%s us" %
      (flight_s, alloc["cycles"], rate_hz, alloc["overruns"], alloc["missed_periods"],
       alloc["wake_latency_us"].get("p99") if isinstance(alloc["wake_latency_us"], dict) else alloc["wake_latency_us"]))
print("measured: can tx_frames=%s dropped_full=%s dropped_down=%s tx_errors=%s link_down_events=%s reopens=%s "
      "health_faulty_writes=%s rx_transfers=%s state_received=%s" %
      tuple(can.get(k) for k in ("tx_frames", "tx_dropped_full", "tx_dropped_down", "tx_errors", "link_down_events",
                                 "reopens", "health_faulty_writes", "rx_transfers", "state_received")))
print("measured: emulator raw_commands=%s array_commands=%s kernel_drops=%s wall_s=%s plant_s=%s telemetry_dropped=%s" %
      tuple(emu.get(k) for k in ("raw_commands", "array_commands", "kernel_drops", "wall_s", "plant_s", "telemetry_dropped")))
print("measured: failsafe final_mode=%s reason=%s transitions=%s pd_ticks=%s output_errors=%s" %
      (fs["final_mode"], fs["reason"], fs["transitions"], fs["pd_ticks"], fs["output_errors"]))
heap = {k: v["heap_allocations_after_arm"] for k, v in rt["threads"].items()}
check(all(v == 0 for v in heap.values()), "no heap allocation in the real-time threads after arming (%s)" % heap)
if mode == "dds":
    locks = {k: v["lock_acquisitions_after_arm"] for k, v in rt["threads"].items()}
    check(rt["monitor"]["hooks_installed"] is True and all(v == 0 for v in locks.values()),
          "no lock acquisition in the real-time threads after arming, hooks installed (%s)" % locks)
check(fs["nonfinite_commands_to_hal"] == 0, "no non-finite command reached the CAN HAL")
writes = can.get("writes", 0)
raw = int(emu.get("raw_commands", "0"))

print("measured: alloc compute p50=%s p99=%s us, wake p50=%s p99=%s us; rx crc=%s toggle=%s malformed=%s missed_start=%s "
      "interrupted=%s timeouts=%s duplicates=%s telemetry_malformed=%s reassembler_frames=%s" %
      (alloc["compute_us"].get("p50"), alloc["compute_us"].get("p99"), alloc["wake_latency_us"].get("p50"),
       alloc["wake_latency_us"].get("p99"), can.get("rx_crc_errors"), can.get("rx_toggle_errors"), can.get("rx_malformed"),
       can.get("rx_missed_start"), can.get("rx_interrupted"), can.get("rx_timeouts"), can.get("rx_duplicates"),
       can.get("rx_telemetry_malformed"), can.get("rx_reassembler_frames")))


def tracking(tol_used):
    sim = load(out + "/sim/metrics.json")
    r_fc, r_sim = rmse3(met), rmse3(sim)
    print("measured: position RMSE omav_fc --hal can %.4f m, omav_sim %.4f m, ratio %.3f (per axis fc %s sim %s)" %
          (r_fc, r_sim, r_fc / r_sim, met["position_rmse_m"], sim["position_rmse_m"]))
    check(abs(flight_s - secs) < 1.0, "flew the whole %.0f s (%.2f s)" % (secs, flight_s))
    check(r_fc <= (1.0 + tol_used) * r_sim, "position RMSE %.4f m within %.0f %% of omav_sim's %.4f m" % (r_fc, 100 * tol_used, r_sim))
    check(rate_hz > 190.0, "allocation loop kept ~200 Hz (%.1f Hz)" % rate_hz)
    check("-> failsafe" not in fc_txt and fs["pd_ticks"] == 0, "no failsafe during the flight (pd_ticks %s)" % fs["pd_ticks"])
    check(raw >= 0.95 * writes, "emulator decoded >= 95 %% of the RawCommands (%d of %d writes)" % (raw, writes))
    check(can.get("escs_silent", 1) == 0 and can.get("health_ok") is True,
          "actuator health ok at the end (escs_silent=%s health_ok=%s)" % (can.get("escs_silent"), can.get("health_ok")))


def fault_line():
    try:
        txt = open(out + "/fault.txt").read()
        fc_end = float(open(out + "/fc_end.txt").read().split("=")[1])
    except (OSError, ValueError, IndexError) as e:
        check(False, "fault injector output: %s" % e)
        return {}
    print("measured: " + txt.strip().replace("\n", " | ") + " | omav_fc ended at %.2f" % fc_end)
    f = dict(re.findall(r"(\w+)=([-\w.]+)", txt))
    end = float(f.get("end_at", "1e9"))
    check(end < fc_end, "the injection ended (guest uptime %.2f s) before omav_fc did (%.2f s)" % (end, fc_end))
    return f


if mode == "fly":
    tracking(tol)
elif mode == "flood":
    ftol = float(os.environ.get("FAULT_RMSE_TOL", "0.5"))
    tracking(ftol)
    f = fault_line()
    rs, rhz, tn = float(f.get("random_s", "0")), float(f.get("random_hz", "0")), int(f.get("targeted_n", "0"))
    # timeout(1) ends the random flood after random_s (exit 124); the targeted one ends by count.
    check(f.get("random_rc") == "124" and f.get("targeted_rc") == "0" and rs > 0 and tn > 0,
          "cangen floods ran (random %.1f s rc %s, targeted %d frames rc %s)" % (rs, f.get("random_rc"), tn, f.get("targeted_rc")))
    want = tn + 0.5 * rs * rhz
    check(rs > 0 and tn > 0 and int(f.get("bus_tx_delta", "0")) >= want,
          "the flood was on the bus (%s frames sent on vcan0 meanwhile >= %d targeted + half the random flood's %.0f)" %
          (f.get("bus_tx_delta"), tn, rs * rhz))
    garbage = sum(int(can.get(k, 0)) for k in ("rx_crc_errors", "rx_toggle_errors", "rx_malformed", "rx_missed_start",
                                               "rx_interrupted", "rx_timeouts", "rx_duplicates", "rx_telemetry_malformed"))
    drops = int(can.get("rx_kernel_drops", 0))
    check(tn > 0 and garbage + drops >= 0.9 * tn, "the random esc.Status-id frames were counted as faulty by omav_fc's reassembler "
          "(%d fault counts + %d kernel drops for %d frames)" % (garbage, drops, tn))
elif mode == "malformed":
    ftol = float(os.environ.get("FAULT_RMSE_TOL", "0.5"))
    tracking(ftol)
    f = fault_line()
    rounds = int(open(out + "/inject.txt").read().split("=")[1])
    check(f.get("canplayer_rc") == "0", "canplayer replayed the injected frames (rc %s)" % f.get("canplayer_rc"))
    for key, what in (("rx_crc_errors", "bad CRC"), ("rx_toggle_errors", "toggle error"),
                      ("rx_missed_start", "frame after the toggle error"), ("rx_interrupted", "missing end"),
                      ("rx_telemetry_malformed", "truncated payload")):
        check(int(can.get(key, -1)) == rounds, "%s counted once per round: %s == %d (%s)" % (what, key, rounds, can.get(key)))
elif mode == "dds":
    # The same flight with the UDP state packet, flown first in the same guest: the DDS state
    # path must track as well (RMSE within tol of it, and of omav_sim's).
    tracking(tol)
    udp_rt = load(out + "/fc_udp/runtime.json")
    udp_met = load(out + "/fc_udp/metrics.json")
    r_dds, r_udp = rmse3(met), rmse3(udp_met)
    print("measured: position RMSE --state dds %.4f m, --state hal (UDP) %.4f m, ratio %.3f" % (r_dds, r_udp, r_dds / r_udp))
    check(abs(udp_rt["flight_s"] - secs) < 1.0 and udp_rt["failsafe"]["pd_ticks"] == 0,
          "the UDP reference flight flew the whole %.0f s without failsafe (%.2f s, pd_ticks %s)" %
          (secs, udp_rt["flight_s"], udp_rt["failsafe"]["pd_ticks"]))
    check(r_dds <= (1.0 + tol) * r_udp, "DDS-state RMSE %.4f m within %.0f %% of the UDP-state flight's %.4f m" %
          (r_dds, 100 * tol, r_udp))
    d = rt.get("dds", {})
    od = d.get("odometry", {})
    print("measured: dds %s" % json.dumps(d, sort_keys=True))
    print("measured: sample_to_x0_us dds %s udp %s" % (rt.get("sample_to_x0_us"), udp_rt.get("sample_to_x0_us")))
    check(d.get("state_input") == "dds", "omav_fc's state input was DDS odometry (%s)" % d.get("state_input"))
    check(rt.get("can", {}).get("state_received", 0) == 0,
          "no UDP state packet reached the DDS flight (can.state_received %s)" % rt.get("can", {}).get("state_received"))
    pub = int(emu.get("odometry_published", "0"))
    acc = int(od.get("accepted", 0))
    want = 0.9 * 200.0 * flight_s
    check(acc >= want and pub >= acc, "odometry accepted %d >= 90 %% of 200 Hz x %.1f s, published by the emulator %d" %
          (acc, flight_s, pub))
    bad = sum(int(od.get(k, 0)) for k in ("wrong_frame", "non_finite", "quaternion", "bad_stamp", "implausible",
                                          "stamp_future"))
    check(bad == 0, "no odometry refused as malformed or from the future (%d)" % bad)
    check(int(od.get("stamp_too_old", 0)) <= 0.01 * max(1, acc), "stale odometry at most 1 %% (%s)" % od.get("stamp_too_old"))
elif mode == "esc-silent":
    m = re.search(r"t=([\d.]+) s mode tracking -> failsafe \(reason actuator_error\)", fc_txt)
    arm = re.search(r"armed and tracking at t=([\d.]+) s", fc_txt)
    check(m is not None, "failsafe entered with reason actuator_error (ESC silent)")
    if m and arm:
        dt = float(m.group(1)) - float(arm.group(1))
        print("measured: failsafe %.3f s after take-off (fault at %.2f s)" % (dt, fault_at))
        check(fault_at <= dt <= fault_at + 1.0, "failsafe %.3f s after take-off, within 1 s of the fault at %.2f s" % (dt, fault_at))
    check(can.get("escs_silent", 0) >= 1, "health records the silent ESC (escs_silent=%s)" % can.get("escs_silent"))
    check(can.get("health_faulty_writes", 0) >= 10, "faulty-health writes counted (%s)" % can.get("health_faulty_writes"))
    check(fs["output_errors"] >= 10, "output errors counted by the runtime (%s)" % fs["output_errors"])
elif mode == "link-flap":
    try:
        flap = open(out + "/flap.txt").read()
    except OSError:
        flap = ""
    m = re.search(r"down_s=([\d.]+)", flap)
    check(m is not None and "rc=0" in flap, "the link was flapped (%s)" % flap.strip().replace("\n", " | "))
    if m:
        print("measured: link down %.3f s" % float(m.group(1)))
    check(can.get("link_down_events", 0) >= 1, "link-down event counted (%s)" % can.get("link_down_events"))
    # Down for > 10 ticks: the write errors must enter the actuator failsafe (and PD flies on).
    check(re.search(r"mode tracking -> failsafe \(reason actuator_error\)", fc_txt) is not None,
          "write errors while down entered the actuator failsafe")
    check(can.get("reopens", 0) >= 1, "socket reopened after the link came up (%s)" % can.get("reopens"))
    check(can.get("tx_dropped_down", 0) + can.get("tx_errors", 0) > 0, "send errors while down counted")
    check(fs["output_errors"] > 0, "output errors counted by the runtime (%s)" % fs["output_errors"])
    check(rate_hz > 190.0, "allocation loop kept ~200 Hz through the flap (%.1f Hz)" % rate_hz)
    check(abs(flight_s - secs) < 1.0 and "-> disarmed" not in fc_txt,
          "still flying at the end (%.2f s of %.0f): no failsafe disarm" % (flight_s, secs))
    check(fs["output_errors"] < 0.5 * writes, "writes succeed again after the flap (%s errors of %s)" % (fs["output_errors"], writes))
    check(raw >= 0.8 * writes, "emulator got commands again after the flap (%d RawCommands of %d writes)" % (raw, writes))
    pmax = met["position_max_abs_m"]
    check(max(pmax.values()) < 0.5, "position error stayed below 0.5 m (%s)" % pmax)
else:
    check(False, "unknown mode " + mode)
print("RESULT %s: %s" % (mode, "PASS" if not fails else "FAIL (%d)" % len(fails)))
sys.exit(1 if fails else 0)
