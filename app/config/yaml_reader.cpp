#include "app/config/yaml_reader.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "app/config/config_keys.hpp"
#include "app/config/yaml_document.hpp"

namespace omav::config {

namespace {
std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  return "a mapping";
}
}  // namespace

YamlNode YamlNode::checked(const YAML::Node& doc, const std::string& name) {
  check_document(doc, name);
  check_keys(doc, config_keys(), name);
  return YamlNode(doc, name, "");
}

YamlNode YamlNode::load_file(const std::string& file) {
  return checked(parse_config_text(read_config_text(file), file), file);
}

YamlNode YamlNode::load_string(const std::string& text, const std::string& name) {
  return checked(parse_config_text(text, name), name);
}

std::string YamlNode::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void YamlNode::fail(const std::string& key, const std::string& expected) const {
  throw ConfigError(file_, key_path(key), expected);
}

bool YamlNode::has(const std::string& key) const {
  ask(key);
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

YAML::Node YamlNode::required(const std::string& key) const {
  ask(key);
  if (!node_.IsMap()) throw ConfigError(file_, path_.empty() ? "(top level)" : path_, "a mapping");
  YAML::Node n = node_[key];
  if (!n.IsDefined() || n.IsNull()) fail(key, "a value (key is missing)");
  return n;
}

YamlNode YamlNode::child(const std::string& key) const {
  YAML::Node n = required(key);
  if (!n.IsMap() && !n.IsSequence()) fail(key, "a mapping or a list, got " + describe(n));
  return YamlNode(n, file_, key_path(key), asked_);
}

std::size_t YamlNode::size() const {
  if (!node_.IsSequence()) throw ConfigError(file_, path_, "a list, got " + describe(node_));
  return node_.size();
}

YamlNode YamlNode::at(std::size_t i) const {
  if (!node_.IsSequence() || i >= node_.size())
    throw ConfigError(file_, path_ + "[" + std::to_string(i) + "]", "a list element");
  return YamlNode(node_[i], file_, path_ + "[" + std::to_string(i) + "]", asked_);
}

double YamlNode::number(const std::string& key) const {
  YAML::Node n = required(key);
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
    fail(key, "a finite number, got " + describe(n));
  return v;
}

double YamlNode::positive(const std::string& key) const {
  const double v = number(key);
  if (!(v > 0.0)) fail(key, "a positive number, got " + std::to_string(v));
  return v;
}

double YamlNode::non_negative(const std::string& key) const {
  const double v = number(key);
  if (v < 0.0) fail(key, "a non-negative number, got " + std::to_string(v));
  return v;
}

double YamlNode::in_range(const std::string& key, double lo, double hi) const {
  const double v = number(key);
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "a number in [" << lo << ", " << hi << "], got " << v;
    fail(key, os.str());
  }
  return v;
}

int YamlNode::integer(const std::string& key, int lo, int hi) const {
  YAML::Node n = required(key);
  long long v = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v))
    fail(key, "an integer, got " + describe(n));
  if (v < lo || v > hi)
    fail(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                  std::to_string(v));
  return static_cast<int>(v);
}

bool YamlNode::boolean(const std::string& key) const {
  YAML::Node n = required(key);
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
    fail(key, "true or false, got " + describe(n));
  return v;
}

std::string YamlNode::string(const std::string& key) const {
  YAML::Node n = required(key);
  if (!n.IsScalar()) fail(key, "a string, got " + describe(n));
  return n.Scalar();
}

std::string YamlNode::one_of(const std::string& key, const std::vector<std::string>& choices) const {
  const std::string v = string(key);
  std::string list;
  for (const auto& c : choices) {
    if (c == v) return v;
    list += (list.empty() ? "" : "|") + c;
  }
  fail(key, "one of " + list + ", got '" + v + "'");
}

std::vector<double> YamlNode::numbers(const std::string& key, std::size_t n, double lo) const {
  YAML::Node s = required(key);
  if (!s.IsSequence() || s.size() != n)
    fail(key, "a list of " + std::to_string(n) + " numbers, got " + describe(s));
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    double v = 0.0;
    if (!s[i].IsScalar() || !YAML::convert<double>::decode(s[i], v) || !std::isfinite(v))
      fail(key + "[" + std::to_string(i) + "]", "a finite number, got " + describe(s[i]));
    if (v < lo)
      fail(key + "[" + std::to_string(i) + "]", "a number >= " + std::to_string(lo) +
                                                     ", got " + std::to_string(v));
    out[i] = v;
  }
  return out;
}

Eigen::Vector3d YamlNode::vec3(const std::string& key) const {
  const auto v = numbers(key, 3, -std::numeric_limits<double>::infinity());
  return {v[0], v[1], v[2]};
}

Eigen::Matrix3d YamlNode::mat3(const std::string& key) const {
  YAML::Node s = required(key);
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  if (s.IsSequence() && s.size() == 3 && s[0].IsScalar()) {
    const auto d = numbers(key, 3, -std::numeric_limits<double>::infinity());
    M.diagonal() << d[0], d[1], d[2];
    return M;
  }
  if (s.IsSequence() && s.size() == 3) {
    for (std::size_t r = 0; r < 3; ++r) {
      if (!s[r].IsSequence() || s[r].size() != 3)
        fail(key + "[" + std::to_string(r) + "]", "a row of 3 numbers");
      for (std::size_t c = 0; c < 3; ++c) {
        double x = 0.0;
        if (!YAML::convert<double>::decode(s[r][c], x) || !std::isfinite(x))
          fail(key + "[" + std::to_string(r) + "][" + std::to_string(c) + "]", "a finite number");
        M(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = x;
      }
    }
    return M;
  }
  fail(key, "a 3x3 matrix: [d1, d2, d3] (diagonal) or three rows of three numbers");
}

void YamlNode::set_override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(file_, assignment, "an override of the form key.path=value");
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError(file_, key, "a YAML value after '=' (" + e.msg + ")");
  }
  // Walk the dotted path; every component must exist (no silent typos).
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  std::vector<YAML::Node> chain{node_};
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string parent_path = walked;
    walked += (i ? "." : "") + parts[i];
    const YAML::Node& parent = chain.back();
    if (!parent.IsMap() || !parent[parts[i]].IsDefined()) {
      if (known_path_of(config_keys(), key_path(walked)).empty())
        throw ConfigError::problem(file_, walked, "unknown key in --set" +
                                                      did_you_mean(config_keys(), key_path(parent_path), parts[i]) +
                                                      "; expected an existing key");
      throw ConfigError(file_, walked, "an existing key (overrides cannot add keys)");
    }
    chain.push_back(parent[parts[i]]);
  }
  check_document(value, file_, key_path(key), "--set " + key);
  YAML::Node parent = chain[chain.size() - 2];
  parent[parts.back()] = value;
  // The value may hold keys, and a new selector value (geometry type) changes what its
  // siblings may be: the whole document is checked again.
  if (path_.empty()) check_keys(node_, config_keys(), file_, key);
}

double YamlNode::number_or(const std::string& key, double dflt) const {
  return has(key) ? number(key) : dflt;
}

bool YamlNode::boolean_or(const std::string& key, bool dflt) const {
  return has(key) ? boolean(key) : dflt;
}

}  // namespace omav::config
