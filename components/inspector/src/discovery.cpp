#include "sa/inspector/discovery.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cstdio>
#include <thread>

#include "sa/common/edit_distance.hpp"
#include "sa/common/time.hpp"

namespace sa::inspector {
namespace {

constexpr int kMaxSamples = 4096;

// Calls f(sample) for every alive instance in a built-in topic reader (non-destructive read).
template <class T, class F>
void read_alive(dds_entity_t reader, F&& f) {
  std::vector<void*> ptrs(kMaxSamples, nullptr);
  std::vector<dds_sample_info_t> infos(kMaxSamples);
  const dds_return_t n = dds_read(reader, ptrs.data(), infos.data(), kMaxSamples, kMaxSamples);
  if (n <= 0) return;
  for (int i = 0; i < n; ++i) {
    if (infos[i].valid_data && infos[i].instance_state == DDS_IST_ALIVE) f(*static_cast<const T*>(ptrs[i]));
  }
  dds_return_loan(reader, ptrs.data(), n);
}

std::string property(const dds_qos_t* qos, const char* name) {
  char* v = nullptr;
  if (qos == nullptr || !dds_qget_prop(qos, name, &v) || v == nullptr) return {};
  std::string s(v);
  dds_free(v);
  return s;
}

std::shared_ptr<const dds_qos_t> copy_qos(const dds_qos_t* q) {
  dds_qos_t* c = dds_create_qos();
  if (q) dds_copy_qos(c, q);
  return std::shared_ptr<const dds_qos_t>(c, [](const dds_qos_t* x) { dds_delete_qos(const_cast<dds_qos_t*>(x)); });
}

std::vector<std::string> partitions(const dds_qos_t* q) {
  uint32_t n = 0;
  char** ps = nullptr;
  std::vector<std::string> out;
  if (dds_qget_partition(q, &n, &ps)) {
    for (uint32_t i = 0; i < n; ++i) {
      out.emplace_back(ps[i]);
      dds_free(ps[i]);
    }
    dds_free(ps);
  }
  if (out.empty()) out.emplace_back("");  // the default partition
  return out;
}

bool partitions_match(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  for (const auto& x : a) {
    for (const auto& y : b) {
      if (x == y || fnmatch(x.c_str(), y.c_str(), 0) == 0 || fnmatch(y.c_str(), x.c_str(), 0) == 0) return true;
    }
  }
  return false;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + (x.empty() ? std::string("\"\"") : x);
  return s;
}

}  // namespace

std::string guid_hex(const dds_guid_t& g) {
  std::string s;
  char buf[3];
  for (unsigned char b : g.v) {
    std::snprintf(buf, sizeof(buf), "%02x", b);
    s += buf;
  }
  return s;
}

std::string ParticipantInfo::label() const {
  if (host.empty() && process.empty()) return "participant " + guid.substr(0, 24);
  std::string s = process.empty() ? "?" : process;
  if (pid) s += "[" + std::to_string(pid) + "]";
  return s + "@" + (host.empty() ? std::string("?") : host);
}

void Discovery::DescriptorDeleter::operator()(dds_topic_descriptor_t* d) const noexcept {
  if (d) dds_delete_topic_descriptor(d);
}

Discovery::Discovery(dds::Participant& p) : p_(p) {
  auto make = [&](dds_entity_t topic, const char* what) {
    const dds_entity_t r = dds_create_reader(p.handle(), topic, nullptr, nullptr);
    dds::check(r, std::string("dds_create_reader(") + what + ")");
    return dds::Entity(r);
  };
  participants_reader_ = make(DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, "DCPSParticipant");
  publications_reader_ = make(DDS_BUILTIN_TOPIC_DCPSPUBLICATION, "DCPSPublication");
  subscriptions_reader_ = make(DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, "DCPSSubscription");
  dds_guid_t g;
  if (dds_get_guid(p.handle(), &g) == DDS_RETCODE_OK) self_ = guid_hex(g);
}

bool Discovery::refresh() {
  std::map<std::string, ParticipantInfo> parts;
  read_alive<dds_builtintopic_participant_t>(participants_reader_.get(), [&](const dds_builtintopic_participant_t& s) {
    ParticipantInfo info;
    info.guid = guid_hex(s.key);
    if (info.guid == self_) return;
    info.host = property(s.qos, "__Hostname");
    info.process = property(s.qos, "__ProcessName");
    info.addresses = property(s.qos, "__NetworkAddresses");
    const std::string pid = property(s.qos, "__Pid");
    info.pid = pid.empty() ? 0 : std::atoi(pid.c_str());
    parts[info.guid] = std::move(info);
  });
  std::vector<EndpointInfo> eps;
  auto add = [&](bool writer) {
    return [&, writer](const dds_builtintopic_endpoint_t& s) {
      EndpointInfo e;
      e.writer = writer;
      e.guid = guid_hex(s.key);
      e.participant_guid = guid_hex(s.participant_key);
      if (e.participant_guid == self_) return;
      e.topic = s.topic_name ? s.topic_name : "";
      e.type_name = s.type_name ? s.type_name : "";
      e.qos = copy_qos(s.qos);
      eps.push_back(std::move(e));
    };
  };
  read_alive<dds_builtintopic_endpoint_t>(publications_reader_.get(), add(true));
  read_alive<dds_builtintopic_endpoint_t>(subscriptions_reader_.get(), add(false));
  std::sort(eps.begin(), eps.end(), [](const EndpointInfo& a, const EndpointInfo& b) {
    return std::tie(a.topic, a.writer, a.guid) < std::tie(b.topic, b.writer, b.guid);
  });
  std::string fp;
  for (const auto& [g, p] : parts) fp += g + (p.process.empty() ? "-" : "+");
  fp += "|";
  for (const auto& e : eps) fp += e.guid;
  const bool changed = fp != fingerprint_;
  fingerprint_ = std::move(fp);
  participants_ = std::move(parts);
  endpoints_ = std::move(eps);
  return changed;
}

double Discovery::settle(double min_s, double quiet_s, double max_s) {
  const int64_t start = monotonic_now_ns();
  int64_t last_change = start;
  refresh();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const int64_t now = monotonic_now_ns();
    if (refresh()) last_change = now;
    const double waited = ns_to_s(now - start);
    if (waited >= max_s) return waited;
    // An empty domain may just be slow to answer (other hosts): then use the whole budget.
    if (waited >= min_s && ns_to_s(now - last_change) >= quiet_s && !participants_.empty()) return waited;
  }
}

const ParticipantInfo* Discovery::participant(const std::string& guid) const {
  auto it = participants_.find(guid);
  return it == participants_.end() ? nullptr : &it->second;
}

std::vector<TopicSummary> Discovery::topics() const {
  std::map<std::string, TopicSummary> by_name;
  for (const auto& e : endpoints_) {
    TopicSummary& t = by_name[e.topic];
    t.name = e.topic;
    if (std::find(t.type_names.begin(), t.type_names.end(), e.type_name) == t.type_names.end()) {
      t.type_names.push_back(e.type_name);
    }
    (e.writer ? t.writers : t.readers).push_back(e);
  }
  std::vector<TopicSummary> out;
  for (auto& [name, t] : by_name) {
    for (size_t w = 0; w < t.writers.size(); ++w) {
      for (size_t r = 0; r < t.readers.size(); ++r) {
        std::string why = endpoint_incompatibility(t.writers[w], t.readers[r]);
        if (!why.empty()) t.mismatches.push_back(Mismatch{w, r, std::move(why)});
      }
    }
    out.push_back(std::move(t));
  }
  return out;
}

std::string endpoint_incompatibility(const EndpointInfo& writer, const EndpointInfo& reader) {
  std::vector<std::string> why;
  if (writer.type_name != reader.type_name) {
    why.push_back("type names differ (writer " + writer.type_name + ", reader " + reader.type_name + ")");
  }
  const dds_qos_t* w = writer.qos.get();
  const dds_qos_t* r = reader.qos.get();
  if (w == nullptr || r == nullptr) return why.empty() ? "" : why.front();
  if (std::string q = dds::qos_incompatibility(w, r); !q.empty()) why.push_back(q);
  dds_liveliness_kind_t lw = DDS_LIVELINESS_AUTOMATIC, lr = DDS_LIVELINESS_AUTOMATIC;
  dds_duration_t lease_w = DDS_INFINITY, lease_r = DDS_INFINITY;
  dds_qget_liveliness(w, &lw, &lease_w);
  dds_qget_liveliness(r, &lr, &lease_r);
  if (static_cast<int>(lr) > static_cast<int>(lw)) why.push_back("reader liveliness kind stronger than writer's");
  if (lease_w > lease_r) why.push_back("writer liveliness lease longer than the reader's");
  dds_ownership_kind_t ow = DDS_OWNERSHIP_SHARED, orr = DDS_OWNERSHIP_SHARED;
  dds_qget_ownership(w, &ow);
  dds_qget_ownership(r, &orr);
  if (ow != orr) why.push_back("ownership kinds differ (shared vs exclusive)");
  dds_destination_order_kind_t dw = DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP,
                               dr = DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP;
  dds_qget_destination_order(w, &dw);
  dds_qget_destination_order(r, &dr);
  if (static_cast<int>(dr) > static_cast<int>(dw)) why.push_back("reader requests destination order by source timestamp");
  const auto pw = partitions(w), pr = partitions(r);
  if (!partitions_match(pw, pr)) why.push_back("partitions do not overlap (writer " + join(pw) + ", reader " + join(pr) + ")");
  uint32_t nw = 0, nr = 0;
  dds_data_representation_id_t *rw = nullptr, *rr = nullptr;
  const bool has_w = dds_qget_data_representation(w, &nw, &rw);
  const bool has_r = dds_qget_data_representation(r, &nr, &rr);
  if (has_w && has_r && nw > 0 && nr > 0 && std::find(rr, rr + nr, rw[0]) == rr + nr) {
    const char* name = rw[0] == DDS_DATA_REPRESENTATION_XCDR1 ? "XCDR1" : rw[0] == DDS_DATA_REPRESENTATION_XCDR2 ? "XCDR2" : "XML";
    why.push_back(std::string("reader does not accept the writer's data representation (") + name + ")");
  }
  if (rw) dds_free(rw);
  if (rr) dds_free(rr);
  std::string s;
  for (const auto& x : why) s += (s.empty() ? "" : "; ") + x;
  return s;
}

Discovery::DescriptorPtr Discovery::remote_descriptor(const std::string& topic, double timeout_s,
                                                      std::string* why) const {
  DescriptorPtr result;
  std::string reason = "no endpoint of '" + topic + "' is known";
  for (dds_entity_t reader : {publications_reader_.get(), subscriptions_reader_.get()}) {
    std::vector<void*> ptrs(kMaxSamples, nullptr);
    std::vector<dds_sample_info_t> infos(kMaxSamples);
    const dds_return_t n = dds_read(reader, ptrs.data(), infos.data(), kMaxSamples, kMaxSamples);
    for (int i = 0; i < n && !result; ++i) {
      auto* s = static_cast<dds_builtintopic_endpoint_t*>(ptrs[i]);
      if (!infos[i].valid_data || infos[i].instance_state != DDS_IST_ALIVE || s->topic_name == nullptr ||
          topic != s->topic_name || guid_hex(s->participant_key) == self_) {
        continue;
      }
      const dds_typeinfo_t* ti = nullptr;
      if (dds_builtintopic_get_endpoint_type_info(s, &ti) != DDS_RETCODE_OK || ti == nullptr) {
        reason = "the endpoints of '" + topic + "' (type " + (s->type_name ? s->type_name : "?") +
                 ") sent no XTypes type information";
        continue;
      }
      dds_topic_descriptor_t* d = nullptr;
      const dds_return_t rc = dds_create_topic_descriptor(DDS_FIND_SCOPE_GLOBAL, p_.handle(), ti,
                                                          static_cast<dds_duration_t>(timeout_s * 1e9), &d);
      if (rc == DDS_RETCODE_OK && d != nullptr) {
        result.reset(d);
      } else {
        reason = std::string("resolving the type of '") + topic + "' failed: " + dds_strretcode(rc);
      }
    }
    if (n > 0) dds_return_loan(reader, ptrs.data(), n);
    if (result) break;
  }
  if (!result && why) *why = reason;
  return result;
}

std::vector<std::string> closest_names(const std::string& name, const std::vector<std::string>& candidates,
                                       size_t max) {
  std::vector<std::pair<size_t, std::string>> scored;
  for (const auto& c : candidates) {
    // A candidate containing the whole query ("joint" in "sa/leader/joint_state") ranks first.
    const size_t d = c.find(name) != std::string::npos ? 0 : edit_distance(name, c);
    scored.emplace_back(d, c);
  }
  std::sort(scored.begin(), scored.end());
  scored.erase(std::unique(scored.begin(), scored.end()), scored.end());
  std::vector<std::string> out;
  for (size_t i = 0; i < scored.size() && out.size() < max; ++i) out.push_back(scored[i].second);
  return out;
}

}  // namespace sa::inspector
