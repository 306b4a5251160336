#pragma once
// The live view of component health from sa/status, shared by `sa launch` and `sa graph`.
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "sa/dds/component_status.hpp"
#include "sa/dds/endpoint.hpp"

namespace sa::launcher {

struct ComponentHealth : dds::ComponentStatusView {
  int64_t received_mono_ns = 0;  // local receive time (monotonic)
  // False once DDS reports the component's status writer gone (its process exited,
  // or its lease expired: liveliness lost), until a new sample arrives.
  bool alive = true;
};

// Collects the latest status per component from a reader on sa/status.
class StatusCollector {
 public:
  explicit StatusCollector(dds::Participant& p);
  // Takes new samples; returns how many arrived.
  int poll();
  std::map<std::string, ComponentHealth> snapshot() const;
  dds_entity_t reader_handle() const { return reader_.handle(); }

 private:
  dds::Reader<sa_msg_ComponentStatus> reader_;
  mutable std::mutex mutex_;
  std::map<std::string, ComponentHealth> latest_;
};

// A fixed-width text table: component, process, host, state, rate, jitter p99, step p99,
// overruns, deadline misses, restarts (with a restarts map; "-" for processes not in it,
// e.g. another host's), and the component's status detail. Components whose status is
// older than stale_s are marked STALE, those whose writer is gone GONE.
std::string format_status_table(const std::map<std::string, ComponentHealth>& health, double stale_s = 3.0,
                                const std::map<std::string, int>& restarts = {});

}  // namespace sa::launcher
