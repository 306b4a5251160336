#include "sa/runtime/deployment.hpp"

#include <arpa/inet.h>
#include <sched.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>
#include <type_traits>

#include "sa/common/key_values.hpp"
#include "sa/common/yaml.hpp"

namespace sa::runtime {
namespace {

std::string loc(const YAML::Node& n, const std::string& file) { return yaml_position(n, file); }

[[noreturn]] void fail(const YAML::Node& n, const std::string& file, const std::string& what) {
  throw ConfigError(loc(n, file) + ": " + what);
}

// A key as a plain name; a complex key (`? [a, b]`) or a nested map is an error at its place.
std::string key_of(const YAML::Node& key, const std::string& file) {
  if (!key.IsScalar()) fail(key, file, "a key must be a plain name, not a list or a map");
  return key.Scalar();
}

// Replaces ${name} in every scalar of the tree (in place); unknown names are
// errors with the scalar's line.
void substitute(YAML::Node node, const std::map<std::string, std::string>& vars, const std::string& file) {
  if (node.IsScalar()) {
    const std::string text = node.Scalar();
    if (text.find("${") == std::string::npos) return;
    std::string out;
    size_t i = 0;
    while (i < text.size()) {
      if (text[i] == '$' && i + 1 < text.size() && text[i + 1] == '{') {
        const size_t end = text.find('}', i);
        if (end == std::string::npos) fail(node, file, "unterminated ${ in '" + text + "'");
        const std::string name = text.substr(i + 2, end - i - 2);
        auto it = vars.find(name);
        if (it == vars.end()) {
          std::string known;
          for (const auto& [k, v] : vars) known += (known.empty() ? "" : ", ") + k;
          fail(node, file, "unknown variable ${" + name + "} (vars: " + (known.empty() ? "none" : known) + ")");
        }
        out += it->second;
        i = end + 1;
      } else {
        out += text[i++];
      }
    }
    node = out;
    return;
  }
  if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i) substitute(node[i], vars, file);
  } else if (node.IsMap()) {
    for (auto kv : node) {
      if (key_of(kv.first, file) != "vars") substitute(kv.second, vars, file);
    }
  }
}

void check_keys(const YAML::Node& map, const std::string& file, const std::string& what,
                const std::set<std::string>& allowed) {
  if (!map.IsMap()) fail(map, file, what + " must be a map of key: value");
  for (const auto& kv : map) {
    const std::string key = key_of(kv.first, file);
    if (allowed.count(key) == 0) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(kv.first, file, "unknown key '" + key + "' in " + what + " (allowed: " + list + ")");
    }
  }
}

std::string scalar(const YAML::Node& n, const std::string& file, const std::string& what) {
  if (!n.IsScalar()) fail(n, file, what + " must be a single value");
  return n.Scalar();
}

bool boolean(const YAML::Node& n, const std::string& file, const std::string& what) {
  bool on = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, on)) fail(n, file, what + " must be true or false");
  return on;
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 31) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

std::map<std::string, dds::QosProfile, std::less<>> parse_qos_overrides(const YAML::Node& n, const std::string& file) {
  std::map<std::string, dds::QosProfile, std::less<>> out;
  if (!n) return out;
  if (!n.IsMap()) fail(n, file, "qos_overrides must be a map of topic: profile");
  for (const auto& kv : n) {
    try {
      out[key_of(kv.first, file)] = dds::qos_profile_from_string(scalar(kv.second, file, "QoS profile"));
    } catch (const ConfigError& e) {
      fail(kv.second, file, e.what());
    }
  }
  return out;
}

RestartPolicy parse_restart(const YAML::Node& n, const std::string& file) {
  const std::string s = scalar(n, file, "restart");
  if (s == "never") return RestartPolicy::never;
  if (s == "on-failure") return RestartPolicy::on_failure;
  if (s == "always") return RestartPolicy::always;
  fail(n, file, "restart: '" + s + "' must be one of: never, on-failure, always");
}

bool flag(const YAML::Node& n, const std::string& file, const std::string& what) {
  bool on = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, on)) fail(n, file, what + " must be true or false");
  return on;
}

template <class T>
T number(const YAML::Node& n, const std::string& file, const std::string& what) {
  T v{};
  if (!n.IsScalar() || !YAML::convert<T>::decode(n, v)) {
    fail(n, file, what + (std::is_integral_v<T> ? " must be an integer" : " must be a number"));
  }
  return v;
}

// depends_on: a list of process names; a single name is a one-element list.
std::vector<std::string> name_list(const YAML::Node& n, const std::string& file, const std::string& what) {
  std::vector<std::string> out;
  if (n.IsScalar()) {
    out.push_back(n.Scalar());
  } else if (n.IsSequence()) {
    for (const auto& item : n) out.push_back(scalar(item, file, what));
  } else if (!n.IsNull()) {
    fail(n, file, what + " must be a process name or a list of them");
  }
  return out;
}

DeploymentSpec parse_checked(const std::string& raw_text, const std::string& file,
                             const std::map<std::string, std::string>& overrides);

// CPUs to pin to: distinct, within the pinning mask (cpu_set_t holds CPU_SETSIZE CPUs); a CPU
// this host lacks is a pre-flight warning, since the file may be loaded on another host.
std::vector<int> parse_cpus(const YAML::Node& n, const std::string& file) {
  if (!n.IsSequence()) fail(n, file, "cpus must be a list of CPU numbers, e.g. [2, 3]");
  std::vector<int> out;
  for (const auto& c : n) {
    const int cpu = number<int>(c, file, "a cpu");
    if (cpu < 0 || cpu >= CPU_SETSIZE) fail(c, file, "cpu " + std::to_string(cpu) + " must be in 0.." +
                                                      std::to_string(CPU_SETSIZE - 1));
    if (std::find(out.begin(), out.end(), cpu) != out.end()) fail(c, file, "cpu " + std::to_string(cpu) + " is listed twice");
    out.push_back(cpu);
  }
  return out;
}

}  // namespace

uint32_t default_domain() {
  if (const char* env = std::getenv("SA_DOMAIN")) {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end != env && *end == '\0' && v >= 0 && v <= 232) return static_cast<uint32_t>(v);
  }
  return dds::kDefaultDomain;
}

std::map<std::string, std::string> parse_overrides(const std::vector<std::string>& items) {
  std::map<std::string, std::string> out;
  for (const auto& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError("--set '" + item + "': expected name=value");
    out[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return out;
}

const ProcessSpec* DeploymentSpec::find_process(std::string_view n) const {
  for (const auto& p : processes) {
    if (p.name == n) return &p;
  }
  return nullptr;
}

const HostSpec* DeploymentSpec::find_host(std::string_view n) const {
  for (const auto& h : hosts) {
    if (h.name == n) return &h;
  }
  return nullptr;
}

DeploymentSpec load_deployment(const std::string& path, const std::map<std::string, std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot open deployment file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_deployment(ss.str(), path, overrides);
}

DeploymentSpec parse_deployment(const std::string& raw_text, const std::string& file,
                                const std::map<std::string, std::string>& overrides) {
  try {
    return parse_checked(raw_text, file, overrides);
  } catch (const YAML::Exception& e) {
    // A yaml-cpp conversion that no check in parse_checked() foresaw: still with file:line:column.
    throw ConfigError(yaml_error(e, file));
  }
}

namespace {

// The file's vars: with the --set overrides (each must name a var), substituted into `doc`.
std::map<std::string, std::string> apply_vars(YAML::Node& doc, const std::string& file,
                                              const std::map<std::string, std::string>& overrides) {
  std::map<std::string, std::string> vars;
  {
    const YAML::Node& cdoc = doc;
    if (const YAML::Node v = cdoc["vars"]) {
      if (!v.IsMap()) fail(v, file, "vars must be a map of name: value");
      for (const auto& kv : v) vars[key_of(kv.first, file)] = scalar(kv.second, file, "a var");
    }
  }
  for (const auto& [k, v] : overrides) {
    if (vars.count(k) == 0) {
      std::string known;
      for (const auto& [kk, vv] : vars) known += (known.empty() ? "" : ", ") + kk;
      throw ConfigError(file + ": --set " + k + ": no such variable in vars: (" + (known.empty() ? "none" : known) +
                        ")");
    }
    vars[k] = v;
  }
  substitute(doc, vars, file);
  return vars;
}

// name, description, executor, domain, multicast, security.
void parse_header(const YAML::Node& root, const std::string& file, DeploymentSpec& d) {
  if (!root["name"]) throw ConfigError(file + ": missing 'name:'");
  d.name = scalar(root["name"], file, "name");
  if (root["description"]) d.description = scalar(root["description"], file, "description");
  if (root["executor"]) {
    const std::string e = scalar(root["executor"], file, "executor");
    if (e == "realtime") {
      d.executor = ExecutorKind::realtime;
    } else if (e == "lockstep") {
      d.executor = ExecutorKind::lockstep;
    } else {
      fail(root["executor"], file, "executor: '" + e + "' must be realtime or lockstep");
    }
  }
  if (root["domain"]) {
    const int dom = number<int>(root["domain"], file, "domain");
    if (dom < 0 || dom > 232) fail(root["domain"], file, "domain must be in 0..232");
    if (!std::getenv("SA_DOMAIN")) d.domain = static_cast<uint32_t>(dom);
  }
  if (root["multicast"]) d.multicast = boolean(root["multicast"], file, "multicast");
  if (root["security"]) {
    const std::string dir = scalar(root["security"], file, "security");
    const std::filesystem::path base = std::filesystem::path(file).parent_path();
    d.security = dir.empty() || dir.front() == '/' || base.empty() ? dir : (base / dir).string();
  }
}

// lockstep: and realtime: sections.
void parse_executors(const YAML::Node& root, const std::string& file, DeploymentSpec& d) {
  if (const YAML::Node ls = root["lockstep"]) {
    check_keys(ls, file, "lockstep", {"tick_ms"});
    if (ls["tick_ms"]) {
      const double ms = number<double>(ls["tick_ms"], file, "tick_ms");
      if (!(ms > 0 && ms <= 100)) fail(ls["tick_ms"], file, "tick_ms must be in (0, 100]");
      d.tick_ns = static_cast<int64_t>(ms * 1e6 + 0.5);
    }
  }
  if (const YAML::Node rt = root["realtime"]) {
    check_keys(rt, file, "realtime", {"priority", "cpus", "lock_memory", "required", "deadline_miss_budget"});
    if (rt["priority"]) {
      d.fifo_priority = number<int>(rt["priority"], file, "priority");
      // SCHED_FIFO priorities are 1..99 on Linux; 0 keeps the default scheduler.
      if (d.fifo_priority < 0 || d.fifo_priority > 99) {
        fail(rt["priority"], file, "priority must be 0 (default scheduler) or a SCHED_FIFO priority in 1..99");
      }
    }
    if (rt["cpus"]) d.cpus = parse_cpus(rt["cpus"], file);
    if (rt["lock_memory"]) d.lock_memory = flag(rt["lock_memory"], file, "lock_memory");
    if (rt["required"]) d.realtime_required = flag(rt["required"], file, "required");
    if (rt["deadline_miss_budget"]) {
      d.deadline_miss_budget = number<double>(rt["deadline_miss_budget"], file, "deadline_miss_budget");
      if (!(d.deadline_miss_budget >= 0 && d.deadline_miss_budget <= 1)) {
        fail(rt["deadline_miss_budget"], file, "deadline_miss_budget must be a fraction of ticks in [0, 1]");
      }
    }
  }
}

// One entry of hosts:, checked against the hosts before it.
HostSpec parse_host(const YAML::Node& h, const std::string& file, const DeploymentSpec& d) {
  check_keys(h, file, "a host", {"name", "address", "interface"});
  HostSpec hs;
  hs.where = loc(h, file);
  if (!h["name"]) fail(h, file, "a host needs a name");
  hs.name = scalar(h["name"], file, "host name");
  if (!valid_name(hs.name)) fail(h["name"], file, "host name '" + hs.name + "' must be 1-31 of [A-Za-z0-9_-]");
  if (h["address"]) {
    hs.address = scalar(h["address"], file, "address");
    in_addr a{};
    if (inet_pton(AF_INET, hs.address.c_str(), &a) != 1) {
      fail(h["address"], file, "address '" + hs.address + "' must be an IPv4 address such as 192.168.1.10");
    }
  }
  if (h["interface"]) {
    hs.interface = scalar(h["interface"], file, "interface");
    if (hs.interface.empty() || hs.interface.size() > 15 || hs.interface.find_first_of(" /") != std::string::npos) {
      fail(h["interface"], file, "interface '" + hs.interface + "' is not a network interface name (1-15 characters)");
    }
  }
  if (d.find_host(hs.name)) fail(h, file, "duplicate host '" + hs.name + "'");
  for (const auto& other : d.hosts) {
    if (!hs.address.empty() && other.address == hs.address) {
      fail(h["address"], file, "host '" + hs.name + "' has the same address as host '" + other.name + "'");
    }
  }
  return hs;
}

void parse_hosts(const YAML::Node& hosts, const std::string& file, DeploymentSpec& d) {
  if (!hosts) return;
  if (!hosts.IsSequence()) fail(hosts, file, "hosts must be a list of {name:, address:, interface:}");
  for (const auto& h : hosts) d.hosts.push_back(parse_host(h, file, d));
  for (const auto& hs : d.hosts) {
    if (hs.address.empty() && !d.multicast) {
      throw ConfigError(hs.where + ": host '" + hs.name +
                        "' needs an address: with multicast: false the other hosts find it by unicast to "
                        "that address");
    }
  }
}

// One entry of a process's components:; `names`: the component names so far (all processes).
ComponentSpec parse_component(const YAML::Node& c, const std::string& file, std::set<std::string>& names) {
  if (!c.IsMap()) fail(c, file, "a component must be a map (type:, params:)");
  check_keys(c, file, "a component", {"type", "name", "rate_hz", "params", "qos_overrides"});
  ComponentSpec cs;
  cs.where = loc(c, file);
  if (!c["type"]) fail(c, file, "a component needs a type");
  cs.type = scalar(c["type"], file, "type");
  cs.name = c["name"] ? scalar(c["name"], file, "name") : cs.type;
  if (!valid_name(cs.name)) fail(c, file, "component name '" + cs.name + "' must be 1-31 of [A-Za-z0-9_-]");
  if (!names.insert(cs.name).second) fail(c, file, "duplicate component name '" + cs.name + "'");
  if (c["rate_hz"]) {
    cs.rate_hz = number<double>(c["rate_hz"], file, "rate_hz");
    if (!(cs.rate_hz > 0 && cs.rate_hz <= 10000)) fail(c["rate_hz"], file, "rate_hz must be in (0, 10000]");
  }
  if (c["params"]) cs.params.reset(c["params"]);
  if (cs.params && !cs.params.IsMap() && !cs.params.IsNull()) fail(cs.params, file, "params must be a map");
  cs.qos_overrides = parse_qos_overrides(c["qos_overrides"], file);
  return cs;
}

// restart, max_restarts, restart_backoff_s, heartbeat_timeout_s, realtime, cpus, priority.
void parse_process_options(const YAML::Node& p, const std::string& file, ProcessSpec& ps) {
  if (p["restart"]) ps.restart = parse_restart(p["restart"], file);
  if (p["max_restarts"]) {
    ps.max_restarts = number<int>(p["max_restarts"], file, "max_restarts");
    if (ps.max_restarts < 0 || ps.max_restarts > 1000) fail(p["max_restarts"], file, "max_restarts must be in 0..1000");
  }
  if (p["restart_backoff_s"]) {
    ps.restart_backoff_s = number<double>(p["restart_backoff_s"], file, "restart_backoff_s");
    if (!(ps.restart_backoff_s >= 0 && ps.restart_backoff_s <= 600)) {
      fail(p["restart_backoff_s"], file, "restart_backoff_s must be in [0, 600]");
    }
  }
  if (p["heartbeat_timeout_s"]) {
    ps.heartbeat_timeout_s = number<double>(p["heartbeat_timeout_s"], file, "heartbeat_timeout_s");
    // The status heartbeat is 1 Hz: below 2 s a single late sample would kill the process.
    if (!(ps.heartbeat_timeout_s == 0 || (ps.heartbeat_timeout_s >= 2 && ps.heartbeat_timeout_s <= 3600))) {
      fail(p["heartbeat_timeout_s"], file, "heartbeat_timeout_s must be 0 (off) or in [2, 3600] s");
    }
  }
  if (p["realtime"]) ps.realtime = flag(p["realtime"], file, "realtime");
  if (p["cpus"]) ps.cpus = parse_cpus(p["cpus"], file);
  if (p["priority"]) {
    ps.priority = number<int>(p["priority"], file, "priority");
    if (ps.priority < 0 || ps.priority > 99) fail(p["priority"], file, "priority must be in 0..99 (0: default scheduler)");
  }
}

// What the processes: entries share while they are parsed.
struct ProcessesSeen {
  std::set<std::string> component_names, disabled;
  std::map<std::string, std::string> depends_where;  // process -> file:line:column of its depends_on
};

// One enabled entry of processes:.
ProcessSpec parse_process(const YAML::Node& p, const std::string& file, const DeploymentSpec& d,
                          ProcessesSeen& seen) {
  ProcessSpec ps;
  ps.where = loc(p, file);
  if (!p["name"]) fail(p, file, "a process needs a name");
  ps.name = scalar(p["name"], file, "process name");
  if (!valid_name(ps.name)) fail(p["name"], file, "process name '" + ps.name + "' must be 1-31 of [A-Za-z0-9_-]");
  if (d.find_process(ps.name)) fail(p["name"], file, "duplicate process '" + ps.name + "'");
  if (p["host"]) {
    ps.host = scalar(p["host"], file, "host");
    if (!d.hosts.empty() && !d.find_host(ps.host)) fail(p["host"], file, "unknown host '" + ps.host + "'");
  } else if (!d.hosts.empty()) {
    fail(p, file, "process '" + ps.name + "' needs a host: (the file has a hosts: section)");
  }
  parse_process_options(p, file, ps);
  if (p["depends_on"]) {
    ps.depends_on = name_list(p["depends_on"], file, "depends_on");
    seen.depends_where[ps.name] = loc(p["depends_on"], file);
  }
  const YAML::Node comps = p["components"];
  if (!comps || !comps.IsSequence() || comps.size() == 0) {
    fail(p, file, "process '" + ps.name + "' needs a non-empty components: list");
  }
  for (const auto& c : comps) ps.components.push_back(parse_component(c, file, seen.component_names));
  return ps;
}

void parse_processes(const YAML::Node& procs, const std::string& file, DeploymentSpec& d, ProcessesSeen& seen) {
  if (!procs || !procs.IsSequence() || procs.size() == 0) {
    throw ConfigError(file + ": 'processes:' must be a non-empty list");
  }
  for (const auto& p : procs) {
    if (!p.IsMap()) fail(p, file, "a process must be a map (name:, components:)");
    check_keys(p, file, "a process", {"name", "host", "components", "restart", "max_restarts", "restart_backoff_s",
                                      "heartbeat_timeout_s", "depends_on", "enabled", "realtime", "cpus", "priority"});
    // enabled: false (usually through a variable) leaves the process out of the graph, e.g.
    // the camera relay and logger of a trial that is not recorded.
    if (p["enabled"]) {
      if (!boolean(p["enabled"], file, "enabled")) {
        if (p["name"]) seen.disabled.insert(scalar(p["name"], file, "process name"));
        continue;
      }
    }
    d.processes.push_back(parse_process(p, file, d, seen));
  }
  if (d.processes.empty()) throw ConfigError(file + ": every process is disabled (enabled: false)");
}

// Drops dependencies on disabled processes; every other one must name another process,
// and depends_on must be acyclic.
void check_depends_on(DeploymentSpec& d, ProcessesSeen& seen) {
  for (auto& p : d.processes) {
    std::erase_if(p.depends_on, [&](const std::string& dep) { return seen.disabled.count(dep) > 0; });
  }
  for (const auto& p : d.processes) {
    for (const auto& dep : p.depends_on) {
      const std::string& where = seen.depends_where[p.name];
      if (!d.find_process(dep)) {
        std::string known;
        for (const auto& q : d.processes) known += (known.empty() ? "" : ", ") + q.name;
        throw ConfigError(where + ": depends_on: unknown process '" + dep + "' (processes: " + known + ")");
      }
      if (dep == p.name) throw ConfigError(where + ": a process cannot depend on itself");
    }
  }
  // Depth-first search with colours.
  std::map<std::string, int> colour;  // 0 new, 1 on the stack, 2 done
  std::vector<std::string> path;
  std::function<void(const ProcessSpec&)> visit = [&](const ProcessSpec& p) {
    colour[p.name] = 1;
    path.push_back(p.name);
    for (const auto& dep : p.depends_on) {
      if (colour[dep] == 1) {
        std::string cycle;
        for (auto it = std::find(path.begin(), path.end(), dep); it != path.end(); ++it) cycle += *it + " -> ";
        throw ConfigError(seen.depends_where[p.name] + ": depends_on has a cycle: " + cycle + dep);
      }
      if (colour[dep] == 0) visit(*d.find_process(dep));
    }
    path.pop_back();
    colour[p.name] = 2;
  };
  for (const auto& p : d.processes) {
    if (colour[p.name] == 0) visit(p);
  }
}

DeploymentSpec parse_checked(const std::string& raw_text, const std::string& file,
                             const std::map<std::string, std::string>& overrides) {
  YAML::Node doc = parse_yaml(raw_text, file);
  if (!doc.IsMap()) throw ConfigError(file + ": a deployment file must be a YAML map (name:, processes:, ...)");
  const std::map<std::string, std::string> vars = apply_vars(doc, file, overrides);
  const YAML::Node root = doc;
  YAML::Emitter emitted;
  emitted << root;
  const std::string text = emitted.c_str();

  DeploymentSpec d;
  d.file = file;
  d.vars = vars;
  d.domain = default_domain();
  char hash[17];
  std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(fnv1a64(text)));
  d.content_hash = hash;

  check_keys(root, file, "the deployment",
             {"name", "description", "executor", "domain", "vars", "lockstep", "realtime", "qos_overrides", "hosts",
              "processes", "multicast", "security"});
  parse_header(root, file, d);
  parse_executors(root, file, d);
  d.qos_overrides = parse_qos_overrides(root["qos_overrides"], file);
  parse_hosts(root["hosts"], file, d);
  ProcessesSeen seen;
  parse_processes(root["processes"], file, d, seen);
  check_depends_on(d, seen);
  return d;
}

}  // namespace

std::vector<const ProcessSpec*> DeploymentSpec::processes_on(std::string_view host) const {
  std::vector<const ProcessSpec*> out;
  for (const auto& p : processes) {
    if (hosts.empty() || p.host == host) out.push_back(&p);
  }
  return out;
}

int max_participant_index(const DeploymentSpec& d) {
  size_t most = 0;
  for (const auto& h : d.hosts) most = std::max(most, d.processes_on(h.name).size());
  if (d.hosts.empty()) most = d.processes.size();
  // Each process is one participant; the launcher, its pre-flight link and a few
  // tools (sa topic, sa graph, a recorder) need indices too.
  return std::max<int>(20, static_cast<int>(most) + 12);
}

DdsPorts dds_ports(const DeploymentSpec& d) {
  const int base = 7400 + 250 * static_cast<int>(d.domain);
  return DdsPorts{base, base + 1, base + 10, base + 11 + 2 * max_participant_index(d)};
}

std::string host_dds_xml(const DeploymentSpec& d, std::string_view host) {
  if (d.hosts.empty()) throw ConfigError(d.file + ": no hosts: section, so no per-host DDS configuration");
  const HostSpec* self = d.find_host(host);
  if (!self) {
    std::string names;
    for (const auto& h : d.hosts) names += (names.empty() ? "" : ", ") + h.name;
    throw ConfigError(d.file + ": no host named '" + std::string(host) + "' (hosts: " + names + ")");
  }
  const DdsPorts ports = dds_ports(d);
  std::string x;
  x += "<CycloneDDS xmlns=\"https://cdds.io/config\">\n";
  std::string file = d.file;  // "--" may not appear inside an XML comment
  for (size_t i = file.find("--"); i != std::string::npos; i = file.find("--", i)) file.replace(i, 2, "-_");
  x += "  <!-- Generated from " + file + " for host '" + self->name +
       "' (sa launch --print-dds-config); edit the deployment's hosts: section, not this. -->\n";
  x += "  <!-- UDP ports (domain " + std::to_string(d.domain) + "): unicast " + std::to_string(ports.unicast_first) +
       "-" + std::to_string(ports.unicast_last) +
       (d.multicast ? ", multicast " + std::to_string(ports.multicast_discovery) + "-" +
                          std::to_string(ports.multicast_data)
                    : std::string()) +
       " -->\n";
  x += "  <Domain id=\"any\">\n    <General>\n      <Interfaces>\n";
  if (!self->interface.empty()) {
    x += "        <NetworkInterface name=\"" + self->interface + "\"/>\n";
  } else {
    x += "        <NetworkInterface address=\"" + self->address + "\"/>\n";
  }
  x += "      </Interfaces>\n";
  x += std::string("      <AllowMulticast>") + (d.multicast ? "true" : "false") + "</AllowMulticast>\n";
  x += "    </General>\n    <Discovery>\n";
  x += "      <ParticipantIndex>auto</ParticipantIndex>\n";
  x += "      <MaxAutoParticipantIndex>" + std::to_string(max_participant_index(d)) + "</MaxAutoParticipantIndex>\n";
  x += "      <Peers>\n";
  // Every host including this one: with multicast off, processes on the same host
  // also find each other only through the peer list.
  for (const auto& h : d.hosts) {
    if (!h.address.empty()) x += "        <Peer Address=\"" + h.address + "\"/>\n";
  }
  x += "      </Peers>\n    </Discovery>\n  </Domain>\n</CycloneDDS>\n";
  return x;
}

dds::DomainConfig host_domain_config(const DeploymentSpec& d, std::string_view host) {
  if (d.hosts.empty()) return dds::default_domain_config(d.domain);
  dds::DomainConfig c;
  c.domain_id = d.domain;
  c.xml = host_dds_xml(d, host);
  return c;
}

}  // namespace sa::runtime
