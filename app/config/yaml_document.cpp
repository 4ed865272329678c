#include "app/config/yaml_document.hpp"

#include <sys/stat.h>

#include <fstream>
#include <map>

#include "app/config/config_error.hpp"

namespace omav::config {

namespace {

std::string too_big(std::size_t got) {
  return "a config file of at most 1 MiB (" + std::to_string(kMaxConfigBytes) + " bytes), got " +
         std::to_string(got) + " bytes";
}

std::string line_of(const YAML::Node& n) {
  return n.Mark().is_null() ? "?" : std::to_string(n.Mark().line + 1);
}

struct Walk {
  const std::string& name;
  const std::string& label;
  std::size_t values{0};

  void node(const YAML::Node& n, const std::string& path, int depth) {
    if (++values > kMaxConfigValues)
      throw ConfigError(name, path.empty() ? "(top level)" : path,
                        "at most " + std::to_string(kMaxConfigValues) + " values (aliases expanded)");
    if (depth > kMaxConfigDepth)
      throw ConfigError(name, path, "at most " + std::to_string(kMaxConfigDepth) +
                                        " levels of nesting (a recursive alias?)");
    if (n.IsSequence()) {
      for (std::size_t i = 0; i < n.size(); ++i) node(n[i], path + "[" + std::to_string(i) + "]", depth + 1);
    } else if (n.IsMap()) {
      std::map<std::string, YAML::Node> seen;
      for (const auto& kv : n) {
        if (kv.first.IsScalar()) {
          const std::string key = kv.first.Scalar();
          const std::string full = path.empty() ? key : path + "." + key;
          const auto it = seen.find(key);
          if (it != seen.end())
            throw ConfigError::problem(
                name, full,
                "duplicate key (" +
                    (label.empty() ? "lines " + line_of(it->second) + " and " + line_of(kv.first)
                                   : "twice in " + label) +
                    "; give each key once)");
          seen.emplace(key, kv.first);
          node(kv.second, full, depth + 1);
        } else {
          node(kv.first, path + ".(key)", depth + 1);
          node(kv.second, path + ".(value)", depth + 1);
        }
      }
    }
  }
};

}  // namespace

std::string read_config_text(const std::string& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) throw ConfigError(file, "(file)", "a readable YAML file");
  if (S_ISDIR(st.st_mode)) throw ConfigError(file, "(file)", "a readable YAML file, got a directory");
  if (S_ISREG(st.st_mode) && static_cast<std::size_t>(st.st_size) > kMaxConfigBytes)
    throw ConfigError(file, "(file)", too_big(static_cast<std::size_t>(st.st_size)));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file, "(file)", "a readable YAML file");
  // Bounded read: a pipe or a file that grew after stat() is cut at the limit and refused.
  std::string text(kMaxConfigBytes + 1, '\0');
  in.read(&text[0], static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw ConfigError(file, "(file)", "a readable YAML file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxConfigBytes) throw ConfigError(file, "(file)", too_big(text.size()) + " or more");
  return text;
}

YAML::Node parse_config_text(const std::string& text, const std::string& name) {
  if (text.size() > kMaxConfigBytes) throw ConfigError(name, "(file)", too_big(text.size()));
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name, "(syntax)", "valid YAML (line " + std::to_string(e.mark.line + 1) + ", column " +
                                            std::to_string(e.mark.column + 1) + ": " + e.msg + ")");
  }
}

void check_document(const YAML::Node& doc, const std::string& name, const std::string& path,
                    const std::string& label) {
  Walk{name, label}.node(doc, path, 0);
}

}  // namespace omav::config
