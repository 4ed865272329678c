#include "app/config/scenario_config.hpp"

#include "core/reference/harmonic_reference.hpp"
#include "core/reference/rotation_reference.hpp"
#include "core/reference/step_reference.hpp"

namespace omav::config {

std::vector<std::string> scenario_names(const YamlNode& root) {
  std::vector<std::string> names;
  const YamlNode s = root.child("scenarios");
  for (const auto& kv : s.raw()) names.push_back(kv.first.as<std::string>());
  return names;
}

Scenario parse_scenario(const YamlNode& root, const std::string& name) {
  const YamlNode all = root.child("scenarios");
  if (!all.has(name)) {
    std::string list;
    for (const auto& n : scenario_names(root)) list += (list.empty() ? "" : "|") + n;
    all.fail(name, "a scenario defined in the file (" + list + ")");
  }
  const YamlNode s = all.child(name);
  (void)scenario_overrides(root, name);  // checked here too: parsing a scenario checks all its keys
  Scenario sc;
  sc.name = name;
  sc.duration_s = s.positive("duration_s");
  const std::string type = s.one_of("type", {"harmonic", "step", "rotation"});
  if (type == "harmonic") {
    HarmonicReferenceParams p;
    p.ramp_s = s.non_negative("ramp_s");
    const Vec3 po = s.vec3("position_offset_m");
    const Vec3 pa = s.vec3("position_amplitude_m");
    const auto pp = s.numbers("position_period_s", 3, 1e-3);
    const Vec3 ea = s.vec3("euler_amplitude_rad");
    const auto ep = s.numbers("euler_period_s", 3, 1e-3);
    for (int k = 0; k < 3; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      p.position_m[k] = {po(k), pa(k), pp[kk]};
      p.euler_rad[k] = {0.0, ea(k), ep[kk]};
    }
    sc.reference = std::make_unique<HarmonicReference>(p, "harmonic");
  } else if (type == "rotation") {
    // Hover in place, one smooth rotation about a body axis (rotation_reference.hpp).
    RotationReferenceParams p;
    p.p_W_m = s.vec3("position_m");
    const Vec3 axis = s.vec3("axis_B");
    if (!(axis.norm() > 1e-6)) s.fail("axis_B", "a non-zero rotation axis (body frame), e.g. [0, 1, 0]");
    p.axis_B = axis.normalized();
    constexpr double kDegToRad = 0.017453292519943295;
    p.angle_rad = s.in_range("angle_deg", -720.0, 720.0) * kDegToRad;
    p.start_s = s.non_negative("start_s");
    p.rotation_time_s = s.positive("rotation_time_s");
    sc.reference = std::make_unique<RotationReference>(p, "rotation");
  } else {
    StepReferenceParams p;
    p.start_p_W_m = s.vec3("start_position_m");
    p.position_step_time_s = s.non_negative("position_step_time_s");
    p.position_step_m = s.vec3("position_step_m");
    p.attitude_step_time_s = s.non_negative("attitude_step_time_s");
    p.attitude_step_euler_rad = s.vec3("attitude_step_euler_rad");
    sc.reference = std::make_unique<StepReference>(p);
  }
  return sc;
}

std::vector<std::string> scenario_overrides(const YamlNode& root, const std::string& name) {
  if (!root.has("scenarios")) return {};
  const YamlNode all = root.child("scenarios");
  if (!all.has(name)) return {};
  const YamlNode s = all.child(name);
  if (!s.has("set")) return {};
  const YAML::Node& list = s.raw()["set"];
  const std::string expected = "a list of \"key.path=value\" overrides (as --set), not of scenarios.*";
  if (!list.IsSequence()) s.fail("set", expected);
  std::vector<std::string> out;
  for (const YAML::Node& e : list) {
    if (!e.IsScalar()) s.fail("set", expected);
    const std::string a = e.Scalar();
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0 || a.rfind("scenarios.", 0) == 0) s.fail("set", expected + ", got '" + a + "'");
    out.push_back(a);
  }
  return out;
}

KeyField scenario_keys() {
  using namespace keys;
  return key("scenarios",
             named(selected_by("type", {value("type"), value("duration_s"), value("set")},
                               {{"harmonic", {value("ramp_s"), value("position_offset_m"),
                                              value("position_amplitude_m"), value("position_period_s"),
                                              value("euler_amplitude_rad"), value("euler_period_s")}},
                                {"step", {value("start_position_m"), value("position_step_time_s"),
                                          value("position_step_m"), value("attitude_step_time_s"),
                                          value("attitude_step_euler_rad")}},
                                {"rotation", {value("position_m"), value("axis_B"), value("angle_deg"),
                                              value("start_s"), value("rotation_time_s")}}})));
}

}  // namespace omav::config
