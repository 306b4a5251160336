#pragma once
// The named QoS profiles of SPEC §2, defined once. Deployment files and the topic
// registry refer to them by name.
//
//   control  best effort, keep last 1, deadline 2 ms, volatile       1 kHz loop data
//   state    reliable, keep last 1, transient local                  slowly changing state
//   event    reliable, keep all (bounded), transient local           trial events, switches
//   stream   best effort, keep last 1                                camera images
//   record   reliable, keep last N (N = 4096 by default)             the logger's readers
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <dds/dds.h>

namespace sa::dds {

enum class QosProfile { control, state, event, stream, record };

std::string_view to_string(QosProfile p);
// Throws ConfigError naming the valid profiles.
QosProfile qos_profile_from_string(std::string_view name);
std::vector<std::string_view> qos_profile_names();

// Adjustments applied on top of a profile.
struct QosOptions {
  // Replaces the topic's registry profile (deployment-file override).
  std::optional<QosProfile> profile;
  // Lockstep runs on simulated time: a wall-clock deadline means nothing there, so
  // the executor turns it off for every endpoint (writers and readers alike).
  bool disable_deadline = false;
  std::optional<int32_t> history_depth;  // overrides keep-last depth
  std::optional<int64_t> deadline_ns;    // overrides the profile deadline
};

struct QosDeleter {
  void operator()(dds_qos_t* q) const noexcept { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

QosPtr make_qos(QosProfile profile, const QosOptions& options = {});

inline constexpr int64_t kControlDeadlineNs = 2'000'000;
inline constexpr int32_t kRecordDepth = 4096;
inline constexpr int32_t kEventMaxSamples = 10000;

// Human-readable summary of a QoS object ("reliable, keep last 1, transient local, deadline 2 ms").
std::string describe_qos(const dds_qos_t* qos);

// Why a reader with `requested` cannot match a writer with `offered`, or empty if compatible.
// Checks reliability, durability and deadline (the common causes of "nothing arrives").
std::string qos_incompatibility(const dds_qos_t* offered, const dds_qos_t* requested);

}  // namespace sa::dds
