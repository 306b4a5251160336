#pragma once
// The live component graph: components from the sa/status heartbeat (host, process, state,
// rates, jitter, deadline misses, topics written and read) joined with DDS discovery for the
// participants that publish no status (other tools, non-project programs). Rendered as a
// terminal table or as Graphviz dot.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sa/dds/component_status.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/inspector/discovery.hpp"

namespace sa::inspector {

struct ComponentInfo : dds::ComponentStatusView {
  double age_s = 0;  // since its last status arrived
};

// A participant without component status, with what it writes and reads.
struct OtherParticipant {
  std::string label;  // ParticipantInfo::label()
  std::string host;
  std::vector<std::string> writes, reads;
};

struct GraphModel {
  uint32_t domain = 0;
  std::vector<ComponentInfo> components;  // sorted by host, process, name
  std::vector<OtherParticipant> others;
  size_t participants = 0;                // all discovered (remote) participants
};

// Latest sa/status sample per component (dds::StatusCollector), with its age.
class StatusCollector {
 public:
  explicit StatusCollector(dds::Participant& p) : collector_(p) {}
  // Takes new samples; returns how many arrived.
  int poll() { return collector_.poll(); }
  // Components by name; age_s relative to now.
  std::map<std::string, ComponentInfo> snapshot() const;

 private:
  dds::StatusCollector collector_;
};

// Joins status and discovery. A participant is matched to components by (host, pid).
GraphModel build_graph(uint32_t domain, const std::map<std::string, ComponentInfo>& status, const Discovery& d);

// Components whose status is older than this are shown as STALE.
inline constexpr double kStaleStatusS = 3.0;

std::string format_graph_table(const GraphModel& g);
std::string format_graph_dot(const GraphModel& g);

}  // namespace sa::inspector
