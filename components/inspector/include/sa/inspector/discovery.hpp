#pragma once
// What DDS discovery knows about a domain: every participant and every writer/reader with
// its topic, type name and QoS, from Cyclone's built-in topics (DCPSParticipant,
// DCPSPublication, DCPSSubscription). Works for participants that are not SharedAssembly.
// Our own participant is left out.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <dds/dds.h>

#include "sa/dds/participant.hpp"
#include "sa/dds/qos.hpp"

namespace sa::inspector {

struct ParticipantInfo {
  std::string guid;  // 32 hex digits
  // From the properties Cyclone attaches to its participants (__Hostname, __ProcessName,
  // __Pid, __NetworkAddresses); empty/0 for other DDS implementations.
  std::string host, process, addresses;
  int pid = 0;
  // "sa[1234]@vm" (process[pid]@host), or "participant 0110a2b3..." when the properties are absent.
  std::string label() const;
};

struct EndpointInfo {
  bool writer = false;
  std::string guid, participant_guid;
  std::string topic, type_name;
  std::shared_ptr<const dds_qos_t> qos;  // as discovered (Cyclone fills in defaults)
};

// Why `reader` cannot receive from `writer` (type name, reliability, durability, deadline,
// liveliness, ownership, partition, destination order, data representation), or "".
std::string endpoint_incompatibility(const EndpointInfo& writer, const EndpointInfo& reader);

struct Mismatch {
  size_t writer;  // indices into TopicSummary::writers / readers
  size_t reader;
  std::string reason;
};

struct TopicSummary {
  std::string name;
  std::vector<std::string> type_names;  // normally one; several is itself a problem
  std::vector<EndpointInfo> writers, readers;
  std::vector<Mismatch> mismatches;
};

class Discovery {
 public:
  // Creates the built-in topic readers on `p` (the participant must outlive this object).
  explicit Discovery(dds::Participant& p);

  // Re-reads the built-in topics; returns true if anything changed since the last call.
  bool refresh();
  // Refreshes until at least `min_s` passed and nothing changed for `quiet_s`, or `max_s`
  // passed. Returns the time waited, s.
  double settle(double min_s, double quiet_s, double max_s);

  const std::map<std::string, ParticipantInfo>& participants() const { return participants_; }
  const std::vector<EndpointInfo>& endpoints() const { return endpoints_; }
  // Endpoints grouped by topic (sorted by name), with writer/reader mismatches.
  std::vector<TopicSummary> topics() const;
  // The participant an endpoint belongs to, or nullptr if its participant was not (yet) seen.
  const ParticipantInfo* participant(const std::string& guid) const;

  // A topic descriptor built from the type information a remote endpoint of `topic` sent
  // (XTypes type discovery; resolves dependent types with type-lookup requests for up to
  // `timeout_s`). nullptr with `why` set when no endpoint carries usable type information.
  // Free with dds_delete_topic_descriptor (the deleter does).
  struct DescriptorDeleter {
    void operator()(dds_topic_descriptor_t* d) const noexcept;
  };
  using DescriptorPtr = std::unique_ptr<dds_topic_descriptor_t, DescriptorDeleter>;
  DescriptorPtr remote_descriptor(const std::string& topic, double timeout_s, std::string* why) const;

  std::string own_guid() const { return self_; }

 private:
  dds::Participant& p_;
  dds::Entity participants_reader_, publications_reader_, subscriptions_reader_;
  std::string self_;
  std::map<std::string, ParticipantInfo> participants_;
  std::vector<EndpointInfo> endpoints_;
  std::string fingerprint_;
};

std::string guid_hex(const dds_guid_t& g);

// Names from `candidates` closest to `name` (edit distance), best first.
std::vector<std::string> closest_names(const std::string& name, const std::vector<std::string>& candidates,
                                       size_t max = 3);

}  // namespace sa::inspector
