#pragma once
// Typed, validated parameters read from a YAML map (a component's `params:` block).
// Every read records the key; finish() rejects keys nobody read, so a typo in a
// deployment file is an error naming the key, the file and the line, not a silently
// ignored setting.
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "sa/common/error.hpp"

namespace sa {

class Params {
 public:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  Params() = default;
  // `node` must be a map or null. `source` names where it came from, e.g.
  // "deployment/sim.yaml, component follower_control".
  Params(YAML::Node node, std::string source, std::string file = {});

  bool has(std::string_view key) const;
  double get(std::string_view key, double default_value, double min = -kInf, double max = kInf);
  int64_t get_int(std::string_view key, int64_t default_value, int64_t min = std::numeric_limits<int64_t>::min(),
                  int64_t max = std::numeric_limits<int64_t>::max());
  bool get_bool(std::string_view key, bool default_value);
  // `allowed` empty means any string.
  std::string get_string(std::string_view key, std::string default_value, const std::vector<std::string>& allowed = {});
  std::vector<double> get_list(std::string_view key, std::vector<double> default_value, size_t size = 0,
                               double min = -kInf, double max = kInf);
  std::vector<std::string> get_strings(std::string_view key, std::vector<std::string> default_value);

  template <int N>
  Eigen::Matrix<double, N, 1> get_vector(std::string_view key, const Eigen::Matrix<double, N, 1>& default_value,
                                         double min = -kInf, double max = kInf) {
    std::vector<double> d(default_value.data(), default_value.data() + N);
    auto v = get_list(key, d, N, min, max);
    return Eigen::Map<Eigen::Matrix<double, N, 1>>(v.data());
  }

  // A nested map (empty Params if absent); its keys are checked by its own finish().
  Params sub(std::string_view key);
  // Raw node access for structured values; marks the key as used.
  YAML::Node raw(std::string_view key);

  // Throws ConfigError if any key was never read.
  void finish() const;

  // "deployment/sim.yaml:14" for a key, or the source when the line is unknown.
  std::string where(std::string_view key) const;
  const std::string& source() const { return source_; }
  const std::string& file() const { return file_; }
  // Every scalar key with its textual value (for logging a component's configuration).
  std::map<std::string, std::string> scalars() const;

 private:
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  YAML::Node lookup(std::string_view key);

  YAML::Node node_;
  std::string source_;
  std::string file_;
  std::set<std::string, std::less<>> used_;
};

// Loads a YAML file, turning parser errors into ConfigError with file:line:column.
YAML::Node load_yaml_file(const std::string& path);

// "file:line" for a node (1-based line), or "file" when the node has no mark.
std::string yaml_location(const YAML::Node& node, const std::string& file);

}  // namespace sa
