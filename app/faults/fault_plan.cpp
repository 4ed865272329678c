#include "app/faults/fault_plan.hpp"

#include <cmath>
#include <stdexcept>

namespace omav::faults {

namespace {

// Parses a finite number that fills the whole text.
bool parse_number(const std::string& text, double& out) {
  if (text.empty()) return false;
  try {
    std::size_t used = 0;
    out = std::stod(text, &used);
    return used == text.size() && std::isfinite(out);
  } catch (const std::exception&) {
    return false;
  }
}

[[noreturn]] void fail(const std::string& spec, const std::string& why) {
  throw std::invalid_argument("--fault " + spec + ": " + why);
}

}  // namespace

int FaultPlan::count() const noexcept {
  int n = 0;
  for (double t : {state_stale_at_s, state_nan_at_s, state_jump_at_s, state_attitude_at_s, state_future_at_s,
                   state_past_at_s, cpu_freeze_at_s, actuator_error_at_s, nmpc_fail_at_s,
                   odometry_vanish_at_s})
    if (t >= 0.0) ++n;
  return n;
}

const char* fault_help() noexcept {
  return "inject a fault at flight time T (s since take-off), repeatable: state-stale@T, "
         "state-nan@T[:SAMPLES] (default: all from T), state-jump@T[:METRES] (2 samples, default 10), "
         "state-attitude@T[:DEGREES] (2 samples, default 90), state-future@T[:S] / state-past@T[:S] (one sample "
         "stamped S s off, default 3600, then silence), cpu-freeze@T[:MS] (default 100), "
         "actuator-error@T, nmpc-fail@T, odometry-vanish@T (omav_fc --hal sim --state dds: the mocap's DDS "
         "publisher is deleted)";
}

void add_fault(const std::string& spec, FaultPlan& plan) {
  const auto at = spec.find('@');
  const std::string kind = spec.substr(0, at);
  // Old omav_sim spellings: refused, with the new one named.
  if (kind == "nan") fail(spec, "renamed: use state-nan@T:1 (one NaN sample) or state-nan@T (all from T)");
  if (kind == "jump") fail(spec, "renamed: use state-jump@T:METRES");
  if (kind == "attitude") fail(spec, "renamed: use state-attitude@T:DEGREES");
  if (at == std::string::npos) fail(spec, "expected KIND@SECONDS[:MAGNITUDE]");
  const std::string rest = spec.substr(at + 1);
  const auto colon = rest.find(':');
  double t = 0.0;
  if (!parse_number(rest.substr(0, colon), t) || t < 0.0)
    fail(spec, "expected a time in seconds >= 0 after '@'");
  const bool has_mag = colon != std::string::npos;
  double mag = 0.0;
  if (has_mag && !parse_number(rest.substr(colon + 1), mag)) fail(spec, "expected a number after ':'");

  auto set_time = [&](double& field) {
    if (field >= 0.0) fail(spec, kind + " given twice");
    field = t;
  };
  auto no_magnitude = [&] {
    if (has_mag) fail(spec, kind + " takes no magnitude (" + kind + "@SECONDS)");
  };
  if (kind == "state-stale") {
    no_magnitude();
    set_time(plan.state_stale_at_s);
  } else if (kind == "state-nan") {
    if (has_mag && !(mag >= 1.0 && mag <= 1e6 && mag == std::floor(mag)))
      fail(spec, "the number of NaN samples must be an integer in [1, 1000000]");
    set_time(plan.state_nan_at_s);
    plan.state_nan_samples = has_mag ? static_cast<int>(mag) : 0;
  } else if (kind == "state-jump") {
    if (has_mag && !(std::abs(mag) > 0.0 && std::abs(mag) <= 1e4)) fail(spec, "the jump must be in (0, 10000] metres");
    set_time(plan.state_jump_at_s);
    if (has_mag) plan.state_jump_m = mag;
  } else if (kind == "state-attitude") {
    if (has_mag && !(std::abs(mag) > 0.0 && std::abs(mag) <= 180.0)) fail(spec, "the rotation must be in (0, 180] degrees");
    set_time(plan.state_attitude_at_s);
    if (has_mag) plan.state_attitude_deg = mag;
  } else if (kind == "state-future" || kind == "state-past") {
    if (has_mag && !(mag > 0.0 && mag <= 1e9)) fail(spec, "the stamp offset must be in (0, 1e9] s");
    const bool future = kind == "state-future";
    set_time(future ? plan.state_future_at_s : plan.state_past_at_s);
    if (has_mag) (future ? plan.state_future_s : plan.state_past_s) = mag;
  } else if (kind == "cpu-freeze") {
    if (has_mag && !(mag > 0.0 && mag <= 1000.0)) fail(spec, "the freeze must be in (0, 1000] ms");
    set_time(plan.cpu_freeze_at_s);
    if (has_mag) plan.cpu_freeze_ms = mag;
  } else if (kind == "actuator-error") {
    no_magnitude();
    set_time(plan.actuator_error_at_s);
  } else if (kind == "nmpc-fail") {
    no_magnitude();
    set_time(plan.nmpc_fail_at_s);
  } else if (kind == "odometry-vanish") {
    no_magnitude();
    set_time(plan.odometry_vanish_at_s);
  } else {
    fail(spec, "unknown kind '" + kind +
                   "' (expected state-stale|state-nan|state-jump|state-attitude|state-future|state-past|cpu-freeze|"
                   "actuator-error|nmpc-fail|odometry-vanish)");
  }
}

}  // namespace omav::faults
