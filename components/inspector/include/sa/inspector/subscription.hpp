#pragma once
// A generic reader for any discovered topic: samples arrive as serialized CDR with their
// arrival time, and are decoded (or hex-dumped) by the caller with sa::cdr.
//
// The topic's type comes from the topic registry when the topic (or its type name) is a
// project one, else from the XTypes type information the remote writer sent. The reader's
// QoS is chosen to match every discovered writer: reliable only if all writers are reliable,
// transient-local only if all writers are, keep last 1000, no deadline, XCDR1 and XCDR2.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "sa/cdr/types.hpp"
#include "sa/dds/participant.hpp"
#include "sa/inspector/discovery.hpp"

namespace sa::inspector {

// The project's message types, parsed once from the embedded idl/sa_msgs.idl.
const cdr::Schema& project_schema();

struct RawSample {
  int64_t arrival_mono_ns = 0;      // CLOCK_MONOTONIC when the listener took it
  int64_t arrival_wall_ns = 0;      // CLOCK_REALTIME at the same moment
  int64_t source_timestamp_ns = 0;  // the writer's DDS source timestamp (its wall clock)
  uint32_t size = 0;                // serialized size including the 4-byte encapsulation header
  std::vector<std::byte> data;      // the serialized bytes (empty unless keep_bytes)
};

struct SubscriptionOptions {
  bool keep_bytes = true;             // false for hz/bw: only times and sizes
  double type_lookup_timeout_s = 3.0; // for types resolved through XTypes type lookup
  size_t max_queue = 200000;          // samples not drained beyond this are dropped (counted)
};

class TopicSubscription {
 public:
  // Throws sa::RuntimeError naming the topic and why when no type can be obtained;
  // dds::DdsError when Cyclone refuses the topic or reader.
  TopicSubscription(dds::Participant& p, const Discovery& discovery, const std::string& topic,
                    const SubscriptionOptions& options = {});
  ~TopicSubscription();
  TopicSubscription(const TopicSubscription&) = delete;
  TopicSubscription& operator=(const TopicSubscription&) = delete;

  // Moves the queued samples (oldest first) to the end of `out`; returns how many.
  size_t drain(std::vector<RawSample>& out);
  // Waits until a sample is queued or `timeout_s` passes; true if one is queued.
  bool wait(double timeout_s);

  const std::string& topic() const { return topic_; }
  const std::string& type_name() const { return type_name_; }
  // The sample type in the project IDL, or nullptr (print payloads as hex).
  const cdr::Type* type() const { return type_; }
  // "registry", "registry type", or "remote type information": where the type came from.
  const std::string& type_source() const { return type_source_; }
  std::string qos_text() const;
  uint32_t matched_writers() const;
  uint64_t dropped() const;

 private:
  static void on_data_available(dds_entity_t reader, void* arg);
  void take_all(dds_entity_t reader) noexcept;

  std::string topic_, type_name_, type_source_;
  const cdr::Type* type_ = nullptr;
  SubscriptionOptions options_;
  Discovery::DescriptorPtr descriptor_;  // owned when built from remote type information
  dds::Entity topic_entity_;             // owned unless the participant's registry topic is used
  dds::Entity reader_;
  dds::QosPtr qos_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<RawSample> queue_;
  uint64_t dropped_ = 0;
};

}  // namespace sa::inspector
