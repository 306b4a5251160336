#include "sa/dds/qos.hpp"

#include <cstdlib>
#include <sstream>

#include "sa/common/error.hpp"

namespace sa::dds {

std::string_view to_string(QosProfile p) {
  switch (p) {
    case QosProfile::control: return "control";
    case QosProfile::state: return "state";
    case QosProfile::event: return "event";
    case QosProfile::stream: return "stream";
    case QosProfile::record: return "record";
  }
  return "?";
}

std::vector<std::string_view> qos_profile_names() { return {"control", "state", "event", "stream", "record"}; }

QosProfile qos_profile_from_string(std::string_view name) {
  for (auto p : {QosProfile::control, QosProfile::state, QosProfile::event, QosProfile::stream, QosProfile::record}) {
    if (to_string(p) == name) return p;
  }
  throw sa::ConfigError("unknown QoS profile '" + std::string(name) +
                        "' (profiles: control, state, event, stream, record)");
}

QosPtr make_qos(QosProfile profile, const QosOptions& options) {
  QosPtr q(dds_create_qos());
  dds_qos_t* qos = q.get();
  switch (profile) {
    case QosProfile::control:
      dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
      dds_qset_deadline(qos, kControlDeadlineNs);
      break;
    case QosProfile::state:
      dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
    case QosProfile::event:
      dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_resource_limits(qos, kEventMaxSamples, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
      dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_durability_service(qos, 0, DDS_HISTORY_KEEP_LAST, 1000, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED);
      break;
    case QosProfile::stream:
      dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
      break;
    case QosProfile::record:
      // Reliable with a deep history: the logger takes in batches and must never
      // have a sample overwritten before it took it.
      dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, kRecordDepth);
      dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
      break;
  }
  if (options.history_depth) dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, *options.history_depth);
  if (options.deadline_ns) dds_qset_deadline(qos, *options.deadline_ns);
  if (options.disable_deadline) dds_qset_deadline(qos, DDS_INFINITY);
  return q;
}

std::string describe_qos(const dds_qos_t* qos) {
  std::ostringstream s;
  dds_reliability_kind_t rel;
  dds_duration_t block;
  if (dds_qget_reliability(qos, &rel, &block)) s << (rel == DDS_RELIABILITY_RELIABLE ? "reliable" : "best-effort");
  dds_history_kind_t hk;
  int32_t depth;
  if (dds_qget_history(qos, &hk, &depth)) {
    s << ", " << (hk == DDS_HISTORY_KEEP_ALL ? std::string("keep all") : "keep last " + std::to_string(depth));
  }
  dds_durability_kind_t dk;
  if (dds_qget_durability(qos, &dk)) {
    const char* names[] = {"volatile", "transient local", "transient", "persistent"};
    s << ", " << names[static_cast<int>(dk)];
  }
  dds_duration_t deadline;
  if (dds_qget_deadline(qos, &deadline) && deadline != DDS_INFINITY) {
    s << ", deadline " << static_cast<double>(deadline) / 1e6 << " ms";
  }
  return s.str();
}

std::string qos_incompatibility(const dds_qos_t* offered, const dds_qos_t* requested) {
  std::string why;
  dds_reliability_kind_t ro = DDS_RELIABILITY_BEST_EFFORT, rr = DDS_RELIABILITY_BEST_EFFORT;
  dds_duration_t b;
  dds_qget_reliability(offered, &ro, &b);
  dds_qget_reliability(requested, &rr, &b);
  if (rr == DDS_RELIABILITY_RELIABLE && ro != DDS_RELIABILITY_RELIABLE) {
    why += "reader requests reliable, writer offers best-effort; ";
  }
  dds_durability_kind_t dof = DDS_DURABILITY_VOLATILE, drq = DDS_DURABILITY_VOLATILE;
  dds_qget_durability(offered, &dof);
  dds_qget_durability(requested, &drq);
  if (static_cast<int>(drq) > static_cast<int>(dof)) why += "reader durability stronger than writer's; ";
  dds_duration_t deo = DDS_INFINITY, der = DDS_INFINITY;
  dds_qget_deadline(offered, &deo);
  dds_qget_deadline(requested, &der);
  if (deo > der) why += "writer deadline longer than the reader's; ";
  if (!why.empty()) why.resize(why.size() - 2);
  return why;
}

}  // namespace sa::dds
