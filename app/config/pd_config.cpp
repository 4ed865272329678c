#include "app/config/pd_config.hpp"

namespace omav::config {

namespace {
Vec3 gains(const YamlNode& n, const std::string& key) {
  const auto v = n.numbers(key, 3, 0.0);
  return {v[0], v[1], v[2]};
}
}  // namespace

PdGains parse_pd(const YamlNode& root) {
  const YamlNode p = root.child("pd");
  PdGains g;
  g.kp_pos_1_s2 = gains(p, "kp_pos_1_s2");
  g.kd_pos_1_s = gains(p, "kd_pos_1_s");
  g.kp_att_1_s2 = gains(p, "kp_att_1_s2");
  g.kd_att_1_s = gains(p, "kd_att_1_s");
  return g;
}

KeyField pd_keys() {
  using namespace keys;
  return key("pd", mapping({value("kp_pos_1_s2"), value("kd_pos_1_s"), value("kp_att_1_s2"), value("kd_att_1_s")}));
}

}  // namespace omav::config
