#include "app/config/nmpc_config.hpp"

#include <string>

namespace omav::config {

namespace {

Vec3 vec(const YamlNode& n, const std::string& key, double lo) {
  const auto v = n.numbers(key, 3, lo);
  return {v[0], v[1], v[2]};
}

Vec3 positive_vec(const YamlNode& n, const std::string& key) {
  const Vec3 v = vec(n, key, 0.0);
  for (int i = 0; i < 3; ++i)
    if (!(v(i) > 0.0)) n.fail(key, "a list of 3 numbers > 0");
  return v;
}

// Absent or the word `vehicle`: take the vehicle's limit.
bool from_vehicle(const YamlNode& n, const std::string& key) {
  if (!n.has(key)) return true;
  const YAML::Node v = n.raw()[key];
  return v.IsScalar() && v.Scalar() == "vehicle";
}

}  // namespace

nmpc::NmpcParams parse_nmpc(const YamlNode& root, const WrenchLimits& vehicle_limits) {
  const YamlNode n = root.child("nmpc");
  nmpc::NmpcParams p;
  p.horizon_steps = n.integer("horizon_steps", 1, 1000);
  bool compiled = false;
  std::string sizes;
  for (int N : nmpc::kCompiledHorizons) {
    compiled = compiled || N == p.horizon_steps;
    sizes += (sizes.empty() ? "" : ", ") + std::to_string(N);
  }
  if (!compiled)
    n.fail("horizon_steps", "one of the compiled horizons " + sizes + ", got " +
                                std::to_string(p.horizon_steps));
  p.dt_s = n.in_range("dt_s", 1e-3, 1.0);
  p.integrator_substeps = n.integer("integrator_substeps", 1, 20);

  const YamlNode w = n.child("weights");
  p.q_force = vec(w, "q_force", 0.0);
  p.q_torque = vec(w, "q_torque", 0.0);
  p.q_position = vec(w, "q_position", 0.0);
  p.q_velocity = vec(w, "q_velocity", 0.0);
  p.q_attitude = vec(w, "q_attitude", 0.0);
  p.q_rate = vec(w, "q_rate", 0.0);
  p.r_force_rate = positive_vec(w, "r_force_rate");
  p.r_torque_rate = positive_vec(w, "r_torque_rate");

  const YamlNode b = n.child("bounds");
  p.f_max_B_N = from_vehicle(b, "force_max_B_N") ? Vec3(vehicle_limits.f_max_B_N)
                                                : positive_vec(b, "force_max_B_N");
  if (!from_vehicle(b, "force_min_B_N")) {
    p.f_min_B_N = vec(b, "force_min_B_N", -1e9);
    for (int i = 0; i < 3; ++i)
      if (!(p.f_min_B_N(i) < p.f_max_B_N(i)))
        b.fail("force_min_B_N", "each component below force_max_B_N");
  } else {
    p.f_min_B_N = -p.f_max_B_N;
  }
  p.tau_max_B_Nm = from_vehicle(b, "torque_max_B_Nm") ? Vec3(vehicle_limits.tau_max_B_Nm)
                                                     : positive_vec(b, "torque_max_B_Nm");
  p.fdot_max_B_N_s = positive_vec(b, "force_rate_max_B_N_s");
  p.taudot_max_B_Nm_s = positive_vec(b, "torque_rate_max_B_Nm_s");

  p.terminal_care = n.boolean("terminal_care");
  p.sqp_iterations = n.integer("sqp_iterations", 1, 10);
  p.apply = n.one_of("apply", {"interpolate", "zoh"}) == "zoh" ? nmpc::ApplyMode::kZeroOrderHold
                                                               : nmpc::ApplyMode::kInterpolate;
  p.qp_max_iterations = n.integer("qp_max_iterations", 1, 200);
  p.actuator_lead_s = n.has("actuator_lead_s") ? n.in_range("actuator_lead_s", 0.0, p.dt_s) : 0.0;
  p.qp_tolerance = n.in_range("qp_tolerance", 1e-12, 1e-2);
  p.qp_warm_start_min =
      n.has("qp_warm_start_min") ? n.in_range("qp_warm_start_min", 1e-12, 1.0) : 1e-8;
  const nmpc::NmpcParams d;
  p.qp_warm_start_slack_min = n.has("qp_warm_start_slack_min")
                                  ? n.in_range("qp_warm_start_slack_min", 1e-12, 1e3)
                                  : d.qp_warm_start_slack_min;
  p.qp_warm_start_near_min = n.has("qp_warm_start_near_min")
                                 ? n.in_range("qp_warm_start_near_min", 1e-12, 1.0)
                                 : d.qp_warm_start_near_min;
  p.qp_feedback_budget_us = n.has("qp_feedback_budget_us")
                                ? n.in_range("qp_feedback_budget_us", 0.0, 1e6)
                                : d.qp_feedback_budget_us;
  // Actuator envelope (issue 16, docs/envelope.md): optional, default box. The physical
  // limits (rotor speeds, servo slew rate) come from `vehicle:`; here only the margins.
  if (n.has("wrench_constraints") &&
      n.one_of("wrench_constraints", {"box", "envelope"}) == "envelope")
    p.wrench_constraints = nmpc::WrenchConstraints::kEnvelope;
  if (n.has("envelope")) {
    const YamlNode e = n.child("envelope");
    nmpc::EnvelopeOptions& o = p.envelope.options;
    if (e.has("thrust_margin_fraction"))
      o.thrust_margin = e.in_range("thrust_margin_fraction", 0.0, 0.5);
    if (e.has("tilt_rate_margin_fraction"))
      o.tilt_rate_margin = e.in_range("tilt_rate_margin_fraction", 0.0, 0.9);
    if (e.has("tilt_row_min_thrust_fraction"))
      o.tilt_row_min_thrust = e.in_range("tilt_row_min_thrust_fraction", 0.0, 1.0);
  }
  return p;
}

KeyField nmpc_keys() {
  using namespace keys;
  return key("nmpc",
             mapping({value("horizon_steps"), value("dt_s"), value("integrator_substeps"),
                      key("weights", mapping({value("q_force"), value("q_torque"), value("q_position"),
                                              value("q_velocity"), value("q_attitude"), value("q_rate"),
                                              value("r_force_rate"), value("r_torque_rate")})),
                      key("bounds", mapping({value("force_max_B_N"), value("force_min_B_N"),
                                             value("torque_max_B_Nm"), value("force_rate_max_B_N_s"),
                                             value("torque_rate_max_B_Nm_s")})),
                      value("terminal_care"), value("sqp_iterations"), value("apply"),
                      value("qp_max_iterations"), value("actuator_lead_s"), value("qp_tolerance"),
                      value("qp_warm_start_min"), value("qp_warm_start_slack_min"),
                      value("qp_warm_start_near_min"), value("qp_feedback_budget_us"),
                      value("wrench_constraints"),
                      key("envelope", mapping({value("thrust_margin_fraction"),
                                               value("tilt_rate_margin_fraction"),
                                               value("tilt_row_min_thrust_fraction")}))}));
}

}  // namespace omav::config
