#include "sa/common/params.hpp"
#include "sa/common/yaml.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace sa {

std::string yaml_location(const YAML::Node& node, const std::string& file) {
  const YAML::Mark m = node.Mark();
  if (m.is_null() || m.line < 0) return file;
  return file + ":" + std::to_string(m.line + 1);
}

// Loads a YAML file through parse_yaml(): the same bounds and messages.
YAML::Node load_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot open '" + path + "': " + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_yaml(ss.str(), path);
}

Params::Params(YAML::Node node, std::string source, std::string file)
    : node_(std::move(node)), source_(std::move(source)), file_(std::move(file)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw ConfigError(yaml_location(node_, file_) + ": " + source_ + ": parameters must be a map of key: value");
  }
  if (node_ && node_.IsMap()) {
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) {
        throw ConfigError(yaml_location(kv.first, file_.empty() ? source_ : file_) + ": " + source_ +
                          ": a key must be a plain name, not a list or a map");
      }
    }
  }
}

std::string Params::where(std::string_view key) const {
  if (node_ && node_.IsMap()) {
    for (const auto& kv : node_) {
      if (kv.first.IsScalar() && kv.first.Scalar() == key) return yaml_location(kv.first, file_.empty() ? source_ : file_);
    }
  }
  return file_.empty() ? source_ : yaml_location(node_, file_);
}

void Params::fail(std::string_view key, const std::string& what) const {
  throw ConfigError(where(key) + ": " + source_ + ": parameter '" + std::string(key) + "' " + what);
}

bool Params::has(std::string_view key) const {
  if (!node_ || !node_.IsMap()) return false;
  const YAML::Node& n = node_;  // const access: operator[] must not insert the key
  const YAML::Node v = n[std::string(key)];
  return v.IsDefined() && !v.IsNull();
}

YAML::Node Params::lookup(std::string_view key) {
  used_.insert(std::string(key));
  // An Undefined node (operator bool false) stands for "absent"; YAML::Node() would be null but defined.
  if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& n = node_;  // const access: operator[] must not insert the key
  YAML::Node v = n[std::string(key)];
  if (!v.IsDefined() || v.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
  return v;
}

double Params::get(std::string_view key, double default_value, double min, double max) {
  YAML::Node v = lookup(key);
  double x = default_value;
  if (v) {
    if (!v.IsScalar()) fail(key, "must be a number");
    try {
      x = v.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "= '" + v.as<std::string>() + "' is not a number");
    }
  }
  if (!std::isfinite(x)) fail(key, "must be finite");
  if (x < min || x > max) {
    std::ostringstream s;
    s << "= " << x << " is out of range [" << min << ", " << max << "]";
    fail(key, s.str());
  }
  return x;
}

int64_t Params::get_int(std::string_view key, int64_t default_value, int64_t min, int64_t max) {
  YAML::Node v = lookup(key);
  int64_t x = default_value;
  if (v) {
    if (!v.IsScalar()) fail(key, "must be an integer");
    try {
      x = v.as<int64_t>();
    } catch (const YAML::Exception&) {
      fail(key, "= '" + v.as<std::string>() + "' is not an integer");
    }
  }
  if (x < min || x > max) {
    fail(key, "= " + std::to_string(x) + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return x;
}

bool Params::get_bool(std::string_view key, bool default_value) {
  YAML::Node v = lookup(key);
  if (!v) return default_value;
  try {
    return v.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "= '" + (v.IsScalar() ? v.as<std::string>() : std::string("?")) + "' must be true or false");
  }
}

std::string Params::get_string(std::string_view key, std::string default_value,
                               const std::vector<std::string>& allowed) {
  YAML::Node v = lookup(key);
  std::string s = std::move(default_value);
  if (v) {
    if (!v.IsScalar()) fail(key, "must be a string");
    s = v.as<std::string>();
  }
  if (!allowed.empty()) {
    bool ok = false;
    std::string list;
    for (const auto& a : allowed) {
      ok = ok || a == s;
      list += (list.empty() ? "" : ", ") + a;
    }
    if (!ok) fail(key, "= '" + s + "' must be one of: " + list);
  }
  return s;
}

std::vector<double> Params::get_list(std::string_view key, std::vector<double> default_value, size_t size, double min,
                                     double max) {
  YAML::Node v = lookup(key);
  std::vector<double> out = std::move(default_value);
  if (v) {
    out.clear();
    if (v.IsScalar() && size > 0) {
      // A scalar broadcasts to every element.
      double x = get(key, 0.0, min, max);
      out.assign(size, x);
      return out;
    }
    if (!v.IsSequence()) fail(key, "must be a list of numbers");
    for (size_t i = 0; i < v.size(); ++i) {
      try {
        out.push_back(v[i].as<double>());
      } catch (const YAML::Exception&) {
        fail(key, "[" + std::to_string(i) + "] is not a number");
      }
    }
  }
  if (size > 0 && out.size() != size) {
    fail(key, "has " + std::to_string(out.size()) + " elements, expected " + std::to_string(size));
  }
  for (size_t i = 0; i < out.size(); ++i) {
    if (!std::isfinite(out[i]) || out[i] < min || out[i] > max) {
      std::ostringstream s;
      s << "[" << i << "] = " << out[i] << " is out of range [" << min << ", " << max << "]";
      fail(key, s.str());
    }
  }
  return out;
}

std::vector<std::string> Params::get_strings(std::string_view key, std::vector<std::string> default_value) {
  YAML::Node v = lookup(key);
  if (!v) return default_value;
  std::vector<std::string> out;
  if (v.IsScalar()) {
    // "a,b,c" is accepted as a list too (command lines).
    std::stringstream ss(v.as<std::string>());
    for (std::string item; std::getline(ss, item, ',');) {
      if (!item.empty()) out.push_back(item);
    }
    return out;
  }
  if (!v.IsSequence()) fail(key, "must be a list of strings");
  for (const auto& x : v) out.push_back(x.as<std::string>());
  return out;
}

Params Params::sub(std::string_view key) {
  YAML::Node v = lookup(key);
  if (v && !v.IsMap()) fail(key, "must be a map");
  return Params(v, source_ + "." + std::string(key), file_);
}

YAML::Node Params::raw(std::string_view key) { return lookup(key); }

void Params::finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (used_.count(key) == 0) {
      std::string known;
      for (const auto& u : used_) known += (known.empty() ? "" : ", ") + u;
      throw ConfigError(yaml_location(kv.first, file_.empty() ? source_ : file_) + ": " + source_ +
                        ": unknown parameter '" + key + "' (known: " + known + ")");
    }
  }
}

std::map<std::string, std::string> Params::scalars() const {
  std::map<std::string, std::string> out;
  if (!node_ || !node_.IsMap()) return out;
  for (const auto& kv : node_) {
    if (kv.second.IsScalar()) out[kv.first.as<std::string>()] = kv.second.as<std::string>();
  }
  return out;
}

}  // namespace sa
