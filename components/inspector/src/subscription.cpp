#include "sa/inspector/subscription.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <chrono>

#include "sa/common/error.hpp"
#include "sa/common/time.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/idl/idl_text.hpp"

namespace sa::inspector {
namespace {

constexpr int32_t kHistoryDepth = 1000;

const dds::TopicInfo* registry_entry_for_type(const std::string& type_name) {
  for (const auto& t : dds::all_topics()) {
    if (t.type_name == type_name) return &t;
  }
  return nullptr;
}

// A reader QoS every discovered writer can serve.
dds::QosPtr reader_qos(const std::vector<const EndpointInfo*>& writers, const dds::TopicInfo* info) {
  bool reliable = !writers.empty();
  bool transient_local = !writers.empty();
  for (const EndpointInfo* w : writers) {
    dds_reliability_kind_t rk = DDS_RELIABILITY_RELIABLE;  // DDS default for writers
    dds_duration_t block = 0;
    dds_qget_reliability(w->qos.get(), &rk, &block);
    reliable = reliable && rk == DDS_RELIABILITY_RELIABLE;
    dds_durability_kind_t dk = DDS_DURABILITY_VOLATILE;
    dds_qget_durability(w->qos.get(), &dk);
    transient_local = transient_local && dk != DDS_DURABILITY_VOLATILE;
  }
  if (writers.empty() && info != nullptr) {
    // No writer yet: expect the registry's profile (control/stream: best effort; state: TL).
    auto profile = dds::make_qos(info->qos);
    dds_reliability_kind_t rk = DDS_RELIABILITY_BEST_EFFORT;
    dds_duration_t block = 0;
    dds_qget_reliability(profile.get(), &rk, &block);
    dds_durability_kind_t dk = DDS_DURABILITY_VOLATILE;
    dds_qget_durability(profile.get(), &dk);
    reliable = rk == DDS_RELIABILITY_RELIABLE;
    transient_local = dk != DDS_DURABILITY_VOLATILE;
  }
  dds::QosPtr q(dds_create_qos());
  dds_qset_reliability(q.get(), reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_durability(q.get(), transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, kHistoryDepth);
  dds_qset_deadline(q.get(), DDS_INFINITY);
  const dds_data_representation_id_t reps[] = {DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2};
  dds_qset_data_representation(q.get(), 2, reps);
  return q;
}

}  // namespace

const cdr::Schema& project_schema() {
  static const cdr::Schema schema(sa::idl::idl_text(), "idl/sa_msgs.idl");
  return schema;
}

TopicSubscription::TopicSubscription(dds::Participant& p, const Discovery& discovery, const std::string& topic,
                                     const SubscriptionOptions& options)
    : topic_(topic), options_(options) {
  std::vector<const EndpointInfo*> writers;
  std::string discovered_type;
  for (const auto& e : discovery.endpoints()) {
    if (e.topic != topic) continue;
    if (e.writer) writers.push_back(&e);
    if (discovered_type.empty() || e.writer) discovered_type = e.type_name;
  }
  const dds::TopicInfo* registered = dds::find_topic(topic);
  const dds::TopicInfo* info = nullptr;
  dds_entity_t topic_handle = 0;
  if (registered && (discovered_type.empty() || discovered_type == registered->type_name)) {
    info = registered;
    type_source_ = "registry";
  } else if (!discovered_type.empty()) {
    info = registry_entry_for_type(discovered_type);
    if (info) type_source_ = "registry type";
  } else {
    throw sa::RuntimeError("topic '" + topic + "' has no endpoints and is not in the topic registry");
  }
  if (info) {
    type_name_ = std::string(info->type_name);
    topic_handle = p.topic(*info, topic);
  } else {
    std::string why;
    descriptor_ = discovery.remote_descriptor(topic, options.type_lookup_timeout_s, &why);
    if (!descriptor_) {
      throw sa::RuntimeError("cannot subscribe to '" + topic + "' (type " + discovered_type + "): " + why);
    }
    type_name_ = descriptor_->m_typename ? descriptor_->m_typename : discovered_type;
    type_source_ = "remote type information";
    const dds_entity_t t = dds_create_topic(p.handle(), descriptor_.get(), topic.c_str(), nullptr, nullptr);
    dds::check(t, "dds_create_topic(" + topic + ", remote type " + type_name_ + ")");
    topic_entity_ = dds::Entity(t);
    topic_handle = t;
  }
  type_ = project_schema().find(type_name_);
  qos_ = reader_qos(writers, registered);
  dds_listener_t* listener = dds_create_listener(this);
  dds_lset_data_available(listener, &TopicSubscription::on_data_available);
  const dds_entity_t r = dds_create_reader(p.handle(), topic_handle, qos_.get(), listener);
  dds_delete_listener(listener);
  dds::check(r, "dds_create_reader(" + topic + ")");
  reader_ = dds::Entity(r);
  take_all(r);  // samples the listener may have missed while the reader was being created
}

TopicSubscription::~TopicSubscription() {
  reader_.reset();  // waits for a running listener callback
  topic_entity_.reset();
}

void TopicSubscription::on_data_available(dds_entity_t reader, void* arg) {
  static_cast<TopicSubscription*>(arg)->take_all(reader);
}

// Runs on Cyclone's delivery thread (listener) or the constructing thread; uses only the
// reader handle it is given, never reader_ (which may not be assigned yet).
void TopicSubscription::take_all(dds_entity_t reader) noexcept {
  constexpr uint32_t kBatch = 64;
  ddsi_serdata* sd[kBatch];
  dds_sample_info_t si[kBatch];
  for (;;) {
    const dds_return_t n = dds_takecdr(reader, sd, kBatch, si, DDS_ANY_STATE);
    if (n <= 0) return;
    const int64_t mono = monotonic_now_ns();
    const int64_t wall = wall_now_ns();
    try {
      std::lock_guard lock(mutex_);
      for (int i = 0; i < n; ++i) {
        if (si[i].valid_data) {
          if (queue_.size() >= options_.max_queue) {
            ++dropped_;
          } else {
            RawSample s;
            s.arrival_mono_ns = mono;
            s.arrival_wall_ns = wall;
            s.source_timestamp_ns = si[i].source_timestamp;
            s.size = ddsi_serdata_size(sd[i]);
            if (options_.keep_bytes) {
              s.data.resize(s.size);
              ddsi_serdata_to_ser(sd[i], 0, s.size, s.data.data());
            }
            queue_.push_back(std::move(s));
          }
        }
      }
    } catch (...) {
      // Out of memory in a Cyclone callback: drop the batch rather than unwind into C.
      dropped_ += static_cast<uint64_t>(n);
    }
    for (int i = 0; i < n; ++i) ddsi_serdata_unref(sd[i]);
    cv_.notify_all();
    if (static_cast<uint32_t>(n) < kBatch) return;
  }
}

size_t TopicSubscription::drain(std::vector<RawSample>& out) {
  std::lock_guard lock(mutex_);
  const size_t n = queue_.size();
  for (auto& s : queue_) out.push_back(std::move(s));
  queue_.clear();
  return n;
}

bool TopicSubscription::wait(double timeout_s) {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return !queue_.empty(); });
}

std::string TopicSubscription::qos_text() const { return dds::describe_qos(qos_.get()); }

uint32_t TopicSubscription::matched_writers() const {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(reader_.get(), &st) < 0) return 0;
  return st.current_count;
}

uint64_t TopicSubscription::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

}  // namespace sa::inspector
