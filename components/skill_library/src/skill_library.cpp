#include "sa/skill_library/skill_library.hpp"

#include <dirent.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>

#include <nlohmann/json.hpp>

#include "sa/common/error.hpp"
#include "sa/common/key_values.hpp"
#include "sa/common/time.hpp"
#include "sa/skill_library/builtin_skills.hpp"

namespace sa::skill_library {
namespace {

bool valid_identifier(std::string_view s) {
  if (s.empty() || s.size() > 31) return false;
  if (s[0] < 'a' || s[0] > 'z') return false;
  for (char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

std::string fmt_g(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

std::string real_path(const std::string& path) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf)) return buf;
  return path;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

// ---------------------------------------------------------------------------- catalog

SkillCatalog::SkillCatalog(bool with_builtins) {
  if (with_builtins) add_builtin_skills(*this);
}

void SkillCatalog::add(SkillDescriptor d) {
  const std::string who = "skill '" + d.name + "' (" + current_origin_ + ")";
  if (!valid_identifier(d.name)) {
    throw ConfigError(who + ": invalid skill name; use [a-z][a-z0-9_]*, at most 31 characters");
  }
  if (find(d.name)) {
    throw ConfigError(who + ": a skill of this name exists already (" + find(d.name)->origin + ")");
  }
  if (d.version.empty() || d.version.size() > 15) throw ConfigError(who + ": version must have 1 to 15 characters");
  if (!d.make) throw ConfigError(who + ": no factory (make)");
  if (d.params.size() > 64) throw ConfigError(who + ": at most 64 parameters");
  std::set<std::string> seen;
  for (const auto& p : d.params) {
    if (!valid_identifier(p.name)) {
      throw ConfigError(who + ": invalid parameter name '" + p.name + "'; use [a-z][a-z0-9_]*, at most 31 characters");
    }
    if (!seen.insert(p.name).second) throw ConfigError(who + ": parameter '" + p.name + "' appears twice");
    if (!std::isfinite(p.min) || !std::isfinite(p.max) || !std::isfinite(p.default_value) || p.min > p.max ||
        p.default_value < p.min || p.default_value > p.max) {
      throw ConfigError(who + ": parameter '" + p.name + "' needs finite min <= default <= max (got " +
                        fmt_g(p.min) + " <= " + fmt_g(p.default_value) + " <= " + fmt_g(p.max) + ")");
    }
  }
  // The factory must work, and the defaults must pass the skill's own check.
  std::unique_ptr<Skill> probe = d.make();
  if (!probe) throw ConfigError(who + ": make() returned no skill");
  std::vector<double> defaults;
  for (const auto& p : d.params) defaults.push_back(p.default_value);
  const std::string why = probe->check(ParamView(d.params.data(), defaults.data(), defaults.size()));
  if (!why.empty()) throw ConfigError(who + ": default parameters rejected by the skill: " + why);
  d.origin = current_origin_;
  skills_.push_back(std::move(d));
}

const SkillDescriptor* SkillCatalog::find(std::string_view name) const {
  for (const auto& s : skills_) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

int SkillCatalog::index_of(std::string_view name) const {
  for (size_t i = 0; i < skills_.size(); ++i) {
    if (skills_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::string SkillCatalog::names() const {
  std::string s;
  for (const auto& d : skills_) s += (s.empty() ? "" : ", ") + d.name;
  return s;
}

std::vector<std::string> SkillCatalog::load_plugin(const std::string& path) {
  const std::string canonical = real_path(path);
  if (std::find(loaded_paths_.begin(), loaded_paths_.end(), canonical) != loaded_paths_.end()) return {};
  const PluginCheck check = check_plugin(path);
  if (!check.ok) throw ConfigError(check.error);
  return load_checked_plugin(canonical, path);
}

namespace {

nlohmann::json to_json(const SkillDescriptor& d) {
  nlohmann::json params = nlohmann::json::array();
  for (const auto& p : d.params) {
    params.push_back({{"name", p.name}, {"default", p.default_value}, {"min", p.min}, {"max", p.max},
                      {"unit", p.unit}, {"description", p.description}});
  }
  return {{"name", d.name}, {"version", d.version}, {"description", d.description}, {"uses_axes", d.uses_axes},
          {"params", params}};
}

SkillDescriptor from_json(const nlohmann::json& j, const std::string& origin) {
  SkillDescriptor d;
  d.name = j.at("name").get<std::string>();
  d.version = j.at("version").get<std::string>();
  d.description = j.at("description").get<std::string>();
  d.uses_axes = j.at("uses_axes").get<std::string>();
  for (const auto& p : j.at("params")) {
    d.params.push_back(ParamSpec{p.at("name").get<std::string>(), p.at("default").get<double>(),
                                 p.at("min").get<double>(), p.at("max").get<double>(), p.at("unit").get<std::string>(),
                                 p.at("description").get<std::string>()});
  }
  d.origin = origin;
  return d;
}

}  // namespace

void SkillCatalog::check_in_child(const std::string& path, int fd) {
  prctl(PR_SET_DUMPABLE, 0);  // a plugin that crashes here leaves no core file behind
  nlohmann::json out;
  try {
    SkillCatalog catalog(false);
    catalog.load_checked_plugin(real_path(path), path);
    nlohmann::json skills = nlohmann::json::array();
    for (const auto& d : catalog.skills()) {
      if (!d.make()) throw ConfigError("skill plugin " + path + ": skill '" + d.name + "' makes no object");
      skills.push_back(to_json(d));
    }
    out = {{"skills", skills}};
  } catch (const std::exception& e) {
    out = {{"error", e.what()}};
  }
  const std::string text = out.dump();
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  _exit(0);  // no atexit handlers, no flushing of the parent's stdio buffers
}

SkillCatalog::PluginCheck SkillCatalog::check_plugin(const std::string& path, double timeout_s) {
  PluginCheck r;
  const std::string what = "skill plugin " + path;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    r.error = what + ": cannot check it (pipe: " + std::strerror(errno) + ")";
    return r;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    r.error = what + ": cannot check it (fork: " + std::strerror(errno) + ")";
    return r;
  }
  if (pid == 0) {
    ::close(fds[0]);
    check_in_child(path, fds[1]);
  }
  ::close(fds[1]);
  std::string text;
  const int64_t deadline = monotonic_now_ns() + s_to_ns(timeout_s);
  bool timed_out = false;
  while (true) {
    const int64_t left_ms = (deadline - monotonic_now_ns()) / 1'000'000;
    if (left_ms <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int rc = ::poll(&p, 1, static_cast<int>(std::min<int64_t>(left_ms, 1000)));
    if (rc < 0 && errno != EINTR) break;
    if (rc <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(fds[0], buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the child closed its end: it exited (or crashed)
    text.append(buf, static_cast<size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    r.error = what + ": did not finish loading and registering within " + fmt_g(timeout_s) +
              " s in a check process (killed); not loaded";
    return r;
  }
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    r.error = what + ": crashed while loading or registering its skills (signal " + std::to_string(sig) + ", " +
              strsignal(sig) + ") in a check process; not loaded";
    return r;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || text.empty()) {
    r.error = what + ": its check process exited with status " + std::to_string(WEXITSTATUS(status)) +
              " before answering (the plugin called exit()?); not loaded";
    return r;
  }
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    r.error = what + ": its check process answered garbage (the plugin writes to inherited descriptors?); not loaded";
    return r;
  }
  if (j.contains("error")) {
    r.error = j["error"].get<std::string>();
    return r;
  }
  try {
    for (const auto& d : j.at("skills")) r.skills.push_back(from_json(d, real_path(path)));
  } catch (const nlohmann::json::exception& e) {
    r.error = what + ": unreadable check answer (" + e.what() + ")";
    return r;
  }
  r.ok = true;
  return r;
}

std::vector<std::string> SkillCatalog::load_checked_plugin(const std::string& canonical, const std::string& path) {
  if (std::find(loaded_paths_.begin(), loaded_paths_.end(), canonical) != loaded_paths_.end()) return {};
  // RTLD_LOCAL: plugins do not see each other's symbols; never closed (skill objects and
  // their factories live in the library's code).
  void* handle = dlopen(canonical.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = dlerror();
    throw ConfigError("skill plugin " + path + ": cannot load: " + (e ? e : "unknown error"));
  }
  using AbiFn = int (*)();
  using RegisterFn = void (*)(void*);
  auto abi = reinterpret_cast<AbiFn>(dlsym(handle, kPluginAbiSymbol));
  auto reg = reinterpret_cast<RegisterFn>(dlsym(handle, kPluginRegisterSymbol));
  if (!abi || !reg) {
    dlclose(handle);
    throw ConfigError("skill plugin " + path + ": missing " + std::string(abi ? kPluginRegisterSymbol : kPluginAbiSymbol) +
                      "(); end the plugin source with SA_SKILL_PLUGIN(your_register_function)");
  }
  if (abi() != kSkillAbiVersion) {
    const int v = abi();
    dlclose(handle);
    throw ConfigError("skill plugin " + path + ": built against skill ABI " + std::to_string(v) + ", this host has " +
                      std::to_string(kSkillAbiVersion) + "; rebuild the plugin");
  }
  loaded_paths_.push_back(canonical);
  // Collect first, so that a plugin whose second skill is invalid adds nothing.
  struct Collector final : SkillSink {
    std::vector<SkillDescriptor> items;
    void add(SkillDescriptor d) override { items.push_back(std::move(d)); }
  } collector;
  try {
    reg(static_cast<SkillSink*>(&collector));  // the plugin casts void* back to SkillSink*
  } catch (const std::exception& e) {
    throw ConfigError("skill plugin " + path + ": registration threw: " + e.what());
  }
  if (collector.items.empty()) throw ConfigError("skill plugin " + path + ": registered no skills");
  const size_t before = skills_.size();
  std::vector<std::string> names;
  current_origin_ = canonical;
  try {
    for (auto& d : collector.items) {
      names.push_back(d.name);
      add(std::move(d));
    }
  } catch (...) {
    skills_.resize(before);
    current_origin_ = "built-in";
    throw;
  }
  current_origin_ = "built-in";
  return names;
}

SkillCatalog::ScanResult SkillCatalog::load_plugins(const std::vector<std::string>& dirs) {
  ScanResult r;
  for (const auto& dir : dirs) {
    DIR* dp = opendir(dir.c_str());
    if (!dp) continue;
    std::vector<std::string> files;
    while (dirent* e = readdir(dp)) {
      const std::string n = e->d_name;
      if (n.rfind(kPluginPrefix, 0) == 0 && ends_with(n, kPluginSuffix)) files.push_back(dir + "/" + n);
    }
    closedir(dp);
    std::sort(files.begin(), files.end());  // deterministic order
    for (const auto& f : files) {
      try {
        for (auto& n : load_plugin(f)) r.loaded.push_back(std::move(n));
      } catch (const ConfigError& e) {
        r.errors.emplace_back(e.what());
      }
    }
  }
  return r;
}

std::string SkillCatalog::load_by_name(std::string_view name, const std::vector<std::string>& dirs) {
  if (!valid_identifier(name)) return "invalid skill name '" + std::string(name) + "'";
  const std::string file = std::string(kPluginPrefix) + std::string(name) + kPluginSuffix;
  std::string errors;
  for (const auto& dir : dirs) {
    const std::string path = dir + "/" + file;
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) continue;
    std::fclose(f);
    try {
      load_plugin(path);
    } catch (const ConfigError& e) {
      errors += std::string(errors.empty() ? "" : "; ") + e.what();
      continue;
    }
    if (find(name)) return {};
    return path + " does not register a skill named '" + std::string(name) + "'";
  }
  if (!errors.empty()) return errors;
  std::string where;
  for (const auto& d : dirs) where += (where.empty() ? "" : ":") + d;
  return "unknown skill '" + std::string(name) + "' (known: " + names() + "; no " + file + " on the skill path '" +
         where + "')";
}

std::vector<std::string> skill_search_path(const std::vector<std::string>& configured) {
  std::vector<std::string> out;
  for (const auto& d : configured) {
    if (!d.empty()) out.push_back(d);
  }
  if (const char* env = std::getenv("SA_SKILL_PATH")) {
    std::string_view s(env);
    while (!s.empty()) {
      const size_t c = s.find(':');
      const std::string_view item = s.substr(0, c);
      if (!item.empty()) out.emplace_back(item);
      if (c == std::string_view::npos) break;
      s.remove_prefix(c + 1);
    }
  }
  return out;
}

std::string canonical_params(const SkillDescriptor& d, std::span<const double> values) {
  std::vector<size_t> order(d.params.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return d.params[a].name < d.params[b].name; });
  std::string s;
  char buf[40];
  for (size_t i : order) {
    std::snprintf(buf, sizeof(buf), "%.17g", values[i]);
    s += d.params[i].name;
    s += '=';
    s += buf;
    s += ';';
  }
  return s;
}

uint64_t params_hash(const SkillDescriptor& d, std::span<const double> values) {
  return fnv1a64(canonical_params(d, values));
}

// ---------------------------------------------------------------------------- runner

SkillRunner::SkillRunner(SkillCatalog& catalog, std::string_view initial, std::vector<std::string> search_path)
    : catalog_(catalog), search_path_(std::move(search_path)) {
  ensure_states();
  const int i = catalog_.index_of(initial);
  if (i < 0) {
    throw ConfigError("unknown skill '" + std::string(initial) + "' (known: " + catalog_.names() + ")");
  }
  running_ = target_ = static_cast<size_t>(i);
  scratch_.reserve(64);
}

void SkillRunner::ensure_states() {
  for (size_t i = states_.size(); i < catalog_.size(); ++i) {
    const SkillDescriptor& d = catalog_.at(i);
    State s;
    s.skill = d.make();
    for (const auto& p : d.params) s.values.push_back(p.default_value);
    s.target = s.values;
    s.hash = s.target_hash = params_hash(d, s.values);
    s.skill->set_params(ParamView(d.params.data(), s.values.data(), s.values.size()));
    states_.push_back(std::move(s));
  }
}

std::string SkillRunner::merge(size_t i, std::span<const ParamAssignment> params, std::vector<double>& out) const {
  const SkillDescriptor& d = catalog_.at(i);
  out = states_[i].target;
  for (const auto& a : params) {
    size_t k = 0;
    while (k < d.params.size() && d.params[k].name != a.key) ++k;
    if (k == d.params.size()) {
      std::string known;
      for (const auto& p : d.params) known += (known.empty() ? "" : ", ") + p.name;
      return "unknown parameter '" + std::string(a.key) + "' for skill " + d.name + " (known: " +
             (known.empty() ? "none" : known) + ")";
    }
    const ParamSpec& p = d.params[k];
    if (!std::isfinite(a.value)) return p.name + " must be finite";
    if (a.value < p.min || a.value > p.max) {
      return p.name + " = " + fmt_g(a.value) + " is out of range [" + fmt_g(p.min) + ", " + fmt_g(p.max) + "] " +
             p.unit;
    }
    out[k] = a.value;
  }
  const std::string why = states_[i].skill->check(ParamView(d.params.data(), out.data(), out.size()));
  if (!why.empty()) return why;
  return {};
}

void SkillRunner::configure_skill(std::string_view skill, std::span<const ParamAssignment> params,
                                  const std::string& where) {
  const int i = catalog_.index_of(skill);
  if (i < 0) {
    throw ConfigError(where + ": unknown skill '" + std::string(skill) + "' (known: " + catalog_.names() + ")");
  }
  State& s = states_[static_cast<size_t>(i)];
  std::vector<double> v;
  const std::string why = merge(static_cast<size_t>(i), params, v);
  if (!why.empty()) throw ConfigError(where + ": skill " + std::string(skill) + ": " + why);
  const SkillDescriptor& d = catalog_.at(static_cast<size_t>(i));
  s.values = s.target = v;
  s.hash = s.target_hash = params_hash(d, v);
  s.dirty = false;
  s.skill->set_params(ParamView(d.params.data(), s.values.data(), s.values.size()));
}

std::string SkillRunner::request(std::string_view skill, std::span<const ParamAssignment> params) noexcept {
  try {
    size_t i = target_;
    if (!skill.empty()) {
      int k = catalog_.index_of(skill);
      if (k < 0) {
        if (search_path_.empty()) {
          return "unknown skill '" + std::string(skill) + "' (known: " + catalog_.names() + ")";
        }
        const std::string why = catalog_.load_by_name(skill, search_path_);
        if (!why.empty()) return why;
        ensure_states();
        k = catalog_.index_of(skill);
        if (k < 0) return "unknown skill '" + std::string(skill) + "'";
      }
      i = static_cast<size_t>(k);
    }
    const std::string why = merge(i, params, scratch_);
    if (!why.empty()) return why;
    State& s = states_[i];
    s.target = scratch_;
    s.target_hash = params_hash(catalog_.at(i), s.target);
    s.dirty = s.target != s.values;
    target_ = i;
    pending_ = target_ != running_ || s.dirty;
    return {};
  } catch (const std::exception& e) {
    return std::string("internal error: ") + e.what();
  } catch (...) {
    return "internal error";
  }
}

SkillRunner::Applied SkillRunner::apply_pending(int64_t now_ns) noexcept {
  Applied a;
  if (!pending_) return a;
  a.any = true;
  State& s = states_[target_];
  if (s.dirty) {
    std::copy(s.target.begin(), s.target.end(), s.values.begin());  // same size: no allocation
    s.hash = s.target_hash;
    s.dirty = false;
    const SkillDescriptor& d = catalog_.at(target_);
    s.skill->set_params(ParamView(d.params.data(), s.values.data(), s.values.size()));
  }
  if (target_ != running_) {
    running_ = target_;
    a.switched = true;
    if (active_) {
      s.skill->reset();
      t0_ns_ = now_ns;
    }
  }
  pending_ = false;
  return a;
}

void SkillRunner::set_active(bool active, int64_t now_ns) noexcept {
  if (active && !active_) {
    states_[running_].skill->reset();
    t0_ns_ = now_ns;
  }
  active_ = active;
}

double SkillRunner::time_since_activation(int64_t now_ns) const noexcept {
  return active_ ? 1e-9 * static_cast<double>(now_ns - t0_ns_) : 0.0;
}

void SkillRunner::evaluate(int64_t now_ns, SkillInput& in, Wrench6& f_ff) noexcept {
  f_ff.fill(0.0);
  if (!active_) return;
  in.t = time_since_activation(now_ns);
  states_[running_].skill->evaluate(in, f_ff);
  for (double v : f_ff) {
    if (!std::isfinite(v)) {
      f_ff.fill(0.0);
      ++invalid_outputs_;
      return;
    }
  }
}

}  // namespace sa::skill_library
