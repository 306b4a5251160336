#include "sa/tools/checks.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#include "sa/study/protocol.hpp"
#include "sa/task/task.hpp"

namespace sa::tools {
namespace {

// Whole-string decimal parse; false on anything else (sign where not allowed, spaces,
// hex or octal prefixes, overflow).
bool parse_int(const std::string& s, int64_t& out) {
  if (s.empty() || (s.size() > 1 && s[0] == '0') || (s.size() > 2 && s[0] == '-' && s[1] == '0')) return false;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno != 0 || end != s.c_str() + s.size() || s.find_first_of(" +\t") != std::string::npos) return false;
  out = v;
  return true;
}

bool parse_uint(const std::string& s, uint64_t& out) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || (s.size() > 1 && s[0] == '0')) return false;
  errno = 0;
  const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
  if (errno != 0) return false;
  out = v;
  return true;
}

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

std::string known_task_list() {
  std::string s;
  for (const auto& t : task::list_tasks()) s += (s.empty() ? "" : ", ") + t;
  return s;
}

std::string check_task(const std::string& t) {
  if (t.find('/') != std::string::npos || t.ends_with(".yaml")) {
    return std::filesystem::is_regular_file(t) ? std::string() : "task file '" + t + "' does not exist";
  }
  for (const auto& known : task::list_tasks()) {
    if (known == t) return {};
  }
  return "unknown task '" + t + "' (tasks: " + known_task_list() + "; or a path to a task .yaml)";
}

}  // namespace

CLI::Validator int_in(int64_t lo, int64_t hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        int64_t v = 0;
        if (!parse_int(s, v)) return fmt::format("'{}' is not a decimal integer", s);
        if (v < lo || v > hi) return fmt::format("{} is out of range {}..{}", v, lo, hi);
        return {};
      },
      fmt::format("INT in {}..{}", lo, hi));
}

CLI::Validator uint_in(uint64_t hi) {
  return CLI::Validator(
      [hi](std::string& s) -> std::string {
        uint64_t v = 0;
        if (!parse_uint(s, v)) return fmt::format("'{}' is not a non-negative decimal integer", s);
        if (v > hi) return fmt::format("{} is out of range 0..{}", v, hi);
        return {};
      },
      fmt::format("UINT in 0..{}", hi));
}

CLI::Validator number_in(double lo, double hi, bool lo_open) {
  return CLI::Validator(
      [lo, hi, lo_open](std::string& s) -> std::string {
        double v = 0;
        if (!parse_number(s, v)) return fmt::format("'{}' is not a finite number", s);
        if (lo_open ? !(v > lo) : !(v >= lo)) return fmt::format("{} must be {} {:g}", s, lo_open ? ">" : ">=", lo);
        if (v > hi) return fmt::format("{} must be <= {:g}", s, hi);
        return {};
      },
      fmt::format("NUMBER in {}{:g}, {:g}]", lo_open ? "(" : "[", lo, hi));
}

CLI::Validator positive_seconds() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        double v = 0;
        if (!parse_number(s, v) || !(v > 0)) return fmt::format("'{}' must be a finite number of seconds > 0", s);
        return {};
      },
      "");  // the help already says seconds
}

CLI::Validator known_task() { return CLI::Validator([](std::string& s) { return check_task(s); }, "TASK"); }

CLI::Validator known_tasks() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto items = study::split_list(s);
        if (items.empty()) return "needs at least one task (tasks: " + known_task_list() + ")";
        for (const auto& t : items) {
          if (std::string e = check_task(t); !e.empty()) return e;
        }
        return {};
      },
      "TASK,...");
}

void add_default_checks(CLI::App& app) {
  const CLI::Validator no_sign(
      [](std::string& s) -> std::string {
        uint64_t v = 0;
        return parse_uint(s, v) ? std::string() : "'" + s + "' is not a non-negative decimal integer";
      },
      "");
  const CLI::Validator finite(
      [](std::string& s) -> std::string {
        double v = 0;
        return parse_number(s, v) ? std::string() : "'" + s + "' is not a finite number";
      },
      "");
  for (CLI::Option* o : app.get_options()) {
    const std::string type = o->get_type_name();
    const bool is_uint = type.starts_with("UINT"), is_int = type.starts_with("INT"), is_float = type.starts_with("FLOAT");
    if (is_uint) o->check(no_sign);
    if (is_float) o->check(finite);
    // The same meaning under the same name in every command.
    if (o->check_lname("domain") && (is_uint || is_int)) o->check(int_in(0, 232));
    if ((o->check_lname("duration") || o->check_lname("time-limit")) && is_float) o->check(positive_seconds());
  }
  for (CLI::App* sub : app.get_subcommands({})) add_default_checks(*sub);
}

}  // namespace sa::tools
