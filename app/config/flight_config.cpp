#include "app/config/flight_config.hpp"

#include "core/reference/reference_blend.hpp"

namespace omav::config {

flight::ModeParams parse_flight(const YamlNode& root, const WrenchBounds& nmpc_bounds) {
  const YamlNode f = root.child("flight");
  flight::ModeParams p;
  const YamlNode r = f.child("reference");
  p.plan.margin = r.in_range("margin", 0.05, 1.0);
  p.plan.rate_margin = r.in_range("rate_margin", 0.05, 1.0);
  p.plan.min_duration_s = r.in_range("min_duration_s", 0.01, 60.0);
  p.plan.max_duration_s = r.in_range("max_duration_s", p.plan.min_duration_s, 600.0);
  if (!plan_params_valid(p.plan))
    r.fail("max_duration_s", "at most 2^16 x min_duration_s (the duration search's doublings)");
  p.failsafe_min_duration_s = f.in_range("failsafe_min_duration_s", p.plan.min_duration_s, p.plan.max_duration_s);

  const YamlNode t = f.child("takeoff");
  p.max_takeoff_height_m = t.in_range("max_height_m", 0.05, 1000.0);
  p.takeoff.height_m = t.in_range("height_m", 0.05, p.max_takeoff_height_m);
  p.takeoff.climb_rate_m_s = t.in_range("climb_rate_m_s", 0.01, 10.0);
  p.takeoff.accel_m_s2 = t.in_range("accel_m_s2", 0.01, 10.0);

  const YamlNode l = f.child("land");
  p.land.descent_rate_m_s = l.in_range("descent_rate_m_s", 0.01, 5.0);
  p.land.accel_m_s2 = l.in_range("accel_m_s2", 0.01, 10.0);

  const YamlNode d = f.child("touchdown");
  p.touchdown.max_speed_m_s = d.in_range("max_speed_m_s", 0.001, 2.0);
  p.touchdown.min_lag_m = d.in_range("min_lag_m", 0.001, 2.0);
  p.touchdown.time_s = d.in_range("time_s", 0.01, 10.0);

  const YamlNode a = f.child("prearm");
  p.prearm.window_s = a.in_range("window_s", 0.05, 2.0);
  p.prearm.min_sample_rate_hz = a.in_range("min_sample_rate_hz", 0.0, 10000.0);
  p.prearm.max_speed_m_s = a.in_range("max_speed_m_s", 0.001, 10.0);
  p.prearm.max_rate_rad_s = a.in_range("max_rate_rad_s", 0.001, 10.0);

  const YamlNode g = f.child("degraded");
  p.degraded.window_s = g.in_range("window_s", 0.05, 2.0);
  p.degraded.max_withheld_fraction = g.in_range("max_withheld_fraction", 0.0, 1.0);

  p.bounds = nmpc_bounds;
  return p;
}

KeyField flight_keys() {
  using namespace keys;
  return key("flight",
             mapping({key("reference", mapping({value("margin"), value("rate_margin"), value("min_duration_s"),
                                                 value("max_duration_s")})),
                      value("failsafe_min_duration_s"),
                      key("takeoff", mapping({value("height_m"), value("max_height_m"), value("climb_rate_m_s"),
                                              value("accel_m_s2")})),
                      key("land", mapping({value("descent_rate_m_s"), value("accel_m_s2")})),
                      key("touchdown", mapping({value("max_speed_m_s"), value("min_lag_m"), value("time_s")})),
                      key("prearm", mapping({value("window_s"), value("min_sample_rate_hz"), value("max_speed_m_s"),
                                             value("max_rate_rad_s")})),
                      key("degraded", mapping({value("window_s"), value("max_withheld_fraction")}))}));
}

}  // namespace omav::config
