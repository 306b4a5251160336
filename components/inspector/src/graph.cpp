#include "sa/inspector/graph.hpp"

#include <algorithm>
#include <cstdio>
#include <set>
#include <tuple>

#include "sa/common/time.hpp"

namespace sa::inspector {
namespace {

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

std::string dot_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::map<std::string, ComponentInfo> StatusCollector::snapshot() const {
  const int64_t now = monotonic_now_ns();
  std::map<std::string, ComponentInfo> out;
  for (const auto& [name, h] : collector_.snapshot()) {
    ComponentInfo c;
    static_cast<dds::ComponentStatusView&>(c) = h;
    c.age_s = ns_to_s(now - h.received_mono_ns);
    out.emplace(name, std::move(c));
  }
  return out;
}

GraphModel build_graph(uint32_t domain, const std::map<std::string, ComponentInfo>& status, const Discovery& d) {
  GraphModel g;
  g.domain = domain;
  g.participants = d.participants().size();
  for (const auto& [name, c] : status) g.components.push_back(c);
  std::sort(g.components.begin(), g.components.end(), [](const ComponentInfo& a, const ComponentInfo& b) {
    return std::tie(a.host, a.process, a.component) < std::tie(b.host, b.process, b.component);
  });
  std::set<std::pair<std::string, int>> project_processes;
  for (const auto& c : g.components) project_processes.emplace(c.host, c.pid);
  for (const auto& [guid, p] : d.participants()) {
    if (p.pid != 0 && project_processes.count({p.host, p.pid})) continue;
    OtherParticipant o;
    o.label = p.label();
    o.host = p.host;
    std::set<std::string> w, r;
    for (const auto& e : d.endpoints()) {
      if (e.participant_guid != guid) continue;
      (e.writer ? w : r).insert(e.topic);
    }
    o.writes.assign(w.begin(), w.end());
    o.reads.assign(r.begin(), r.end());
    g.others.push_back(std::move(o));
  }
  std::sort(g.others.begin(), g.others.end(),
            [](const OtherParticipant& a, const OtherParticipant& b) { return a.label < b.label; });
  return g;
}

std::string format_graph_table(const GraphModel& g) {
  std::set<std::string> hosts, processes;
  for (const auto& c : g.components) {
    hosts.insert(c.host);
    processes.insert(c.host + "/" + std::to_string(c.pid));
  }
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "domain %u: %zu component%s (%zu process%s, %zu host%s), %zu other participant%s\n",
                g.domain, g.components.size(), g.components.size() == 1 ? "" : "s", processes.size(),
                processes.size() == 1 ? "" : "es", hosts.size(), hosts.size() == 1 ? "" : "s", g.others.size(),
                g.others.size() == 1 ? "" : "s");
  out += line;
  if (g.components.empty()) {
    out += "no component status on sa/status (no SharedAssembly components running on this domain?)\n";
  } else {
    std::snprintf(line, sizeof(line), "%-20s %-16s %-12s %-20s %-9s %9s %10s %8s\n", "COMPONENT", "TYPE", "HOST",
                  "PROCESS", "STATE", "RATE Hz", "JIT p99us", "DL MISS");
    out += line;
    for (const auto& c : g.components) {
      const std::string proc = c.process + "[" + std::to_string(c.pid) + "]";
      const std::string state = c.age_s > kStaleStatusS ? "STALE" : c.state;
      std::snprintf(line, sizeof(line), "%-20.20s %-16.16s %-12.12s %-20.20s %-9.9s %9.1f %10.1f %8llu\n",
                    c.component.c_str(), c.type.c_str(), c.host.c_str(), proc.c_str(), state.c_str(),
                    c.rate_measured_hz, c.jitter_p99_us, static_cast<unsigned long long>(c.deadline_misses));
      out += line;
      if (!c.writes.empty()) out += "    writes " + join(c.writes) + "\n";
      if (!c.reads.empty()) out += "    reads  " + join(c.reads) + "\n";
    }
  }
  if (!g.others.empty()) {
    out += "OTHER PARTICIPANTS (no component status)\n";
    for (const auto& o : g.others) {
      out += "  " + o.label + "\n";
      if (!o.writes.empty()) out += "    writes " + join(o.writes) + "\n";
      if (!o.reads.empty()) out += "    reads  " + join(o.reads) + "\n";
      if (o.writes.empty() && o.reads.empty()) out += "    (no user endpoints)\n";
    }
  }
  return out;
}

std::string format_graph_dot(const GraphModel& g) {
  std::string out = "digraph sa_graph {\n  rankdir=LR;\n  node [fontname=\"Helvetica\", fontsize=10];\n";
  out += "  label=" + dot_quote("SharedAssembly graph, DDS domain " + std::to_string(g.domain)) + ";\n";
  std::map<std::string, std::vector<std::string>> nodes_by_host;
  std::set<std::string> topics;
  std::string edges;
  for (const auto& c : g.components) {
    const std::string id = "c:" + c.component;
    char rate[64];
    std::snprintf(rate, sizeof(rate), "%.1f Hz", c.rate_measured_hz);
    const std::string label = c.component + "\\n" + c.type + " in " + c.process + "[" + std::to_string(c.pid) +
                              "]\\n" + (c.age_s > kStaleStatusS ? std::string("STALE") : c.state) + " " + rate;
    std::string node = dot_quote(id) + " [shape=box, style=rounded, label=\"" + label + "\"";
    if (c.state == "ERROR" || c.age_s > kStaleStatusS) node += ", color=red";
    node += "];";
    nodes_by_host[c.host].push_back(node);
    for (const auto& t : c.writes) {
      topics.insert(t);
      edges += "  " + dot_quote(id) + " -> " + dot_quote("t:" + t) + ";\n";
    }
    for (const auto& t : c.reads) {
      topics.insert(t);
      edges += "  " + dot_quote("t:" + t) + " -> " + dot_quote(id) + ";\n";
    }
  }
  for (const auto& o : g.others) {
    const std::string id = "p:" + o.label;
    nodes_by_host[o.host].push_back(dot_quote(id) + " [shape=box, style=dashed, label=" + dot_quote(o.label) + "];");
    for (const auto& t : o.writes) {
      topics.insert(t);
      edges += "  " + dot_quote(id) + " -> " + dot_quote("t:" + t) + ";\n";
    }
    for (const auto& t : o.reads) {
      topics.insert(t);
      edges += "  " + dot_quote("t:" + t) + " -> " + dot_quote(id) + " [style=dashed];\n";
    }
  }
  int cluster = 0;
  for (const auto& [host, nodes] : nodes_by_host) {
    out += "  subgraph cluster_" + std::to_string(cluster++) + " {\n    label=" +
           dot_quote("host " + (host.empty() ? std::string("?") : host)) + ";\n";
    for (const auto& n : nodes) out += "    " + n + "\n";
    out += "  }\n";
  }
  for (const auto& t : topics) out += "  " + dot_quote("t:" + t) + " [shape=ellipse, label=" + dot_quote(t) + "];\n";
  out += edges;
  out += "}\n";
  return out;
}

}  // namespace sa::inspector
