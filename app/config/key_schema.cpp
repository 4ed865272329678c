#include "app/config/key_schema.hpp"

#include <algorithm>
#include <cctype>

#include "app/config/config_error.hpp"

namespace omav::config {

namespace keys {
KeyField value(const std::string& name) { return {name, std::make_shared<const KeySchema>()}; }

KeyField key(const std::string& name, KeySchema schema) {
  return {name, std::make_shared<const KeySchema>(std::move(schema))};
}

KeySchema mapping(std::vector<KeyField> fields) {
  KeySchema s;
  s.kind = KeySchema::Kind::kMap;
  s.fields = std::move(fields);
  return s;
}

KeySchema selected_by(const std::string& selector, std::vector<KeyField> common,
                      std::vector<KeyVariant> variants) {
  KeySchema s = mapping(std::move(common));
  s.selector = selector;
  s.variants = std::move(variants);
  return s;
}

KeySchema list_of(KeySchema element) {
  KeySchema s;
  s.kind = KeySchema::Kind::kList;
  s.element = std::make_shared<const KeySchema>(std::move(element));
  return s;
}

KeySchema named(KeySchema element) {
  KeySchema s = list_of(std::move(element));
  s.kind = KeySchema::Kind::kNamed;
  return s;
}
}  // namespace keys

namespace {

const KeyField* find_field(const std::vector<KeyField>& fields, const std::string& name) {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

// The variant a mapping's selector picks (nullptr: no selector, or a value no variant has).
const KeyVariant* selected_variant(const KeySchema& s, const YAML::Node& map) {
  if (s.selector.empty()) return nullptr;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar() || kv.first.Scalar() != s.selector || !kv.second.IsScalar()) continue;
    for (const auto& v : s.variants)
      if (v.selector_value == kv.second.Scalar()) return &v;
  }
  return nullptr;
}

// Keys a mapping takes: its common fields and those of `variant` (of every variant if null).
std::vector<const KeyField*> allowed_fields(const KeySchema& s, const KeyVariant* variant) {
  std::vector<const KeyField*> out;
  for (const auto& f : s.fields) out.push_back(&f);
  for (const auto& v : s.variants)
    if (variant == nullptr || &v == variant)
      for (const auto& f : v.fields)
        if (find_field(s.fields, f.name) == nullptr &&
            std::none_of(out.begin(), out.end(), [&](const KeyField* o) { return o->name == f.name; }))
          out.push_back(&f);
  return out;
}

void collect_paths(const KeySchema& s, const std::string& prefix, std::vector<std::string>& out) {
  switch (s.kind) {
    case KeySchema::Kind::kValue:
      return;
    case KeySchema::Kind::kList:
      collect_paths(*s.element, prefix + "[]", out);
      return;
    case KeySchema::Kind::kNamed: {
      const std::string p = prefix + (prefix.empty() ? "" : ".") + "<name>";
      out.push_back(p);
      collect_paths(*s.element, p, out);
      return;
    }
    case KeySchema::Kind::kMap:
      for (const KeyField* f : allowed_fields(s, nullptr)) {
        const std::string p = prefix + (prefix.empty() ? "" : ".") + f->name;
        out.push_back(p);
        collect_paths(*f->value, p, out);
      }
      return;
  }
}

// "a.b[3].c" → {"a", "b", "[]", "c"}.
std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const char c = path[i];
    if (c == '.') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else if (c == '[') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
      out.emplace_back("[]");
      while (i < path.size() && path[i] != ']') ++i;
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// The schema node at a document path (variants: any), or nullptr; `pattern` gets its known path.
const KeySchema* navigate(const KeySchema& root, const std::string& doc_path, std::string* pattern) {
  const KeySchema* s = &root;
  std::string p;
  for (const auto& c : split_path(doc_path)) {
    if (c == "[]") {
      if (s->kind != KeySchema::Kind::kList) return nullptr;
      p += "[]";
      s = s->element.get();
      continue;
    }
    p += (p.empty() ? "" : ".");
    if (s->kind == KeySchema::Kind::kNamed) {
      p += "<name>";
      s = s->element.get();
    } else if (s->kind == KeySchema::Kind::kMap) {
      const auto fields = allowed_fields(*s, nullptr);
      const auto it = std::find_if(fields.begin(), fields.end(), [&](const KeyField* f) { return f->name == c; });
      if (it == fields.end()) return nullptr;
      p += c;
      s = (*it)->value.get();
    } else {
      return nullptr;
    }
  }
  if (pattern != nullptr) *pattern = p;
  return s;
}

std::string last_component(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string hint(const KeySchema& root, const std::vector<std::string>& candidates,
                 const std::string& parent_path, const std::string& key) {
  const std::string prefix = parent_path.empty() ? "" : parent_path + ".";
  // 1. A close spelling of a key that belongs here (mass_kgg → mass_kg).
  const std::size_t max_d = std::max<std::size_t>(1, std::min<std::size_t>(3, key.size() / 3));
  std::string best;
  std::size_t best_d = max_d + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(key, c);
    if (d < best_d) {
      best = c;
      best_d = d;
    }
  }
  if (!best.empty()) return " (did you mean " + prefix + best + "?)";
  // 2. The key without (or with an extra) unit suffix (mass → mass_kg).
  for (const auto& c : candidates) {
    const std::string a = lower(key), b = lower(c);
    if (b.rfind(a + "_", 0) == 0 || a.rfind(b + "_", 0) == 0) return " (did you mean " + prefix + c + "?)";
  }
  // 3. A key of this name that belongs elsewhere (vehicle.thrust_coeff_N_s2 → vehicle.rotor.…).
  for (const auto& p : known_paths(root))
    if (lower(last_component(p)) == lower(key) && p != prefix + key)
      return " (did you mean " + p + "? that is where this key belongs)";
  std::string list;
  for (const auto& c : candidates) list += (list.empty() ? "" : ", ") + c;
  if (candidates.empty()) return " (" + (parent_path.empty() ? std::string("the top level") : parent_path) + " takes no keys)";
  if (parent_path.empty()) return " (known sections: " + list + ")";
  return " (known keys of " + parent_path + ": " + list + ")";
}

struct Walk {
  const KeySchema& root;
  const std::string& file;
  const std::string& override_path;

  std::string where(const std::string& path, const YAML::Node& key_node) const {
    if (!override_path.empty() &&
        (path == override_path || path.rfind(override_path + ".", 0) == 0 || path.rfind(override_path + "[", 0) == 0))
      return " in --set " + override_path;
    if (key_node.Mark().is_null()) return "";
    return " at line " + std::to_string(key_node.Mark().line + 1);
  }

  void node(const YAML::Node& n, const KeySchema& s, const std::string& path) const {
    switch (s.kind) {
      case KeySchema::Kind::kValue:
        return;
      case KeySchema::Kind::kList:
        if (!n.IsSequence()) return;  // the parser names the wrong shape
        for (std::size_t i = 0; i < n.size(); ++i) node(n[i], *s.element, path + "[" + std::to_string(i) + "]");
        return;
      case KeySchema::Kind::kNamed:
        if (!n.IsMap()) return;
        for (const auto& kv : n) {
          const std::string full = path + "." + name_of(kv.first, path);
          // Every entry is parsed only when chosen (--scenario): its shape is checked now.
          if (s.element->kind == KeySchema::Kind::kMap && !kv.second.IsMap())
            throw ConfigError(file, full, "a mapping of keys" + where(full, kv.first) + " (every entry of " + path +
                                              " is one)");
          node(kv.second, *s.element, full);
        }
        return;
      case KeySchema::Kind::kMap:
        if (n.IsMap()) map(n, s, path);
        return;
    }
  }

  std::string name_of(const YAML::Node& k, const std::string& parent) const {
    if (!k.IsScalar())
      throw ConfigError(file, parent.empty() ? "(top level)" : parent,
                        "plain key names, got a list or mapping as a key" + where(parent, k));
    return k.Scalar();
  }

  void map(const YAML::Node& n, const KeySchema& s, const std::string& path) const {
    const KeyVariant* variant = selected_variant(s, n);
    const auto allowed = allowed_fields(s, variant);
    for (const auto& kv : n) {
      const std::string name = name_of(kv.first, path);
      const std::string full = path.empty() ? name : path + "." + name;
      const auto it = std::find_if(allowed.begin(), allowed.end(), [&](const KeyField* f) { return f->name == name; });
      if (it != allowed.end()) {
        node(kv.second, *(*it)->value, full);
        continue;
      }
      for (const auto& v : s.variants)
        if (find_field(v.fields, name) != nullptr)
          throw ConfigError::problem(file, full, "unknown key for " + s.selector + ": " + variant->selector_value +
                                                     where(full, kv.first) + " (a key of " + s.selector +
                                                     ": " + v.selector_value + ")");
      std::vector<std::string> names;
      for (const KeyField* f : allowed) names.push_back(f->name);
      throw ConfigError::problem(file, full, std::string(path.empty() ? "unknown section" : "unknown key") +
                                                 where(full, kv.first) + hint(root, names, path, name));
    }
  }
};

}  // namespace

std::size_t edit_distance(const std::string& a0, const std::string& b0) {
  const std::string a = lower(a0), b = lower(b0);
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

void check_keys(const YAML::Node& doc, const KeySchema& schema, const std::string& file,
                const std::string& override_path) {
  Walk{schema, file, override_path}.node(doc, schema, "");
}

std::vector<std::string> known_paths(const KeySchema& schema) {
  std::vector<std::string> out;
  collect_paths(schema, "", out);
  return out;
}

std::string known_path_of(const KeySchema& schema, const std::string& doc_path) {
  std::string p;
  return navigate(schema, doc_path, &p) != nullptr ? p : "";
}

std::string did_you_mean(const KeySchema& schema, const std::string& parent_path, const std::string& key) {
  std::vector<std::string> names;
  const KeySchema* s = navigate(schema, parent_path, nullptr);
  if (s != nullptr && s->kind == KeySchema::Kind::kMap)
    for (const KeyField* f : allowed_fields(*s, nullptr)) names.push_back(f->name);
  return hint(schema, names, parent_path, key);
}

}  // namespace omav::config
