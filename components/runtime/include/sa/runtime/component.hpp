#pragma once
// The component base and what a component sees of the runtime.
//
// Lifecycle: configure(params) -> activate() -> step() ... -> deactivate() -> shutdown().
// configure() reads and validates parameters and creates DDS endpoints; it throws
// ConfigError. step() is noexcept and must not allocate on 1 kHz paths. The same
// component code runs under the real-time executor (wall clock) and the lockstep
// executor (simulated time); it only sees the clock through its context.
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/logger.h>

#include "sa/common/params.hpp"
#include "sa/common/time.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/dds/participant.hpp"

namespace sa::runtime {

enum class ExecutorKind { realtime, lockstep };
std::string_view to_string(ExecutorKind k);

// Where a component steps within one tick, in the order data flows through one robot's
// loop: sensing -> state understanding -> allocator -> skill -> control -> arm. A
// simulator is both ends: its step applies the latest command (arm) and publishes the
// new state (sensing), so the command written by control in tick k reaches the arm at
// the start of tick k+1, one period later, as on a 1 kHz robot interface. The simulated
// operator acts on the leader between sensing and understanding; observers (monitor,
// recorder, cameras) see the tick last. Both executors step in this order (a composed
// process, and every process of a lockstep run); equal stages keep deployment order.
enum class TickStage { sensing, operator_input, state_understanding, allocator, skill, control, observer };
std::string_view to_string(TickStage s);

struct TickInfo {
  int64_t now_ns = 0;   // deployment clock at the start of this tick
  uint64_t index = 0;   // ticks since activation
  double dt_s = 0.0;    // nominal period of this component
};

// Fixed-capacity counters a component adds to its status sample.
class StatusReport {
 public:
  static constexpr int kMaxCounters = 32;
  void counter(std::string_view name, int64_t value) noexcept;
  void detail(std::string_view text) noexcept;
  int size() const noexcept { return n_; }
  std::string_view name(int i) const noexcept { return names_[i]; }
  int64_t value(int i) const noexcept { return values_[i]; }
  std::string_view detail() const noexcept { return detail_; }
  void clear() noexcept {
    n_ = 0;
    detail_[0] = '\0';
  }

 private:
  char names_[kMaxCounters][32] = {};
  int64_t values_[kMaxCounters] = {};
  char detail_[128] = {};
  int n_ = 0;
};

// Shared stop request for one executor (signals, a finished trial, a fault).
class StopToken {
 public:
  void request(std::string_view reason) noexcept;
  bool requested() const noexcept { return requested_.load(std::memory_order_acquire); }
  std::string reason() const;

 private:
  std::atomic<bool> requested_{false};
  char reason_[128] = {};
};

// The token of this run of `sa launch` ($SA_RUN_TOKEN, set by the launcher for its
// processes; empty elsewhere). The launcher obeys a shutdown command only when it carries
// the token (args "... token=<token>"), so no other process on the domain can end the run.
const std::string& run_token();
// The args of a launcher shutdown command: "reason=<reason> token=<run_token()>".
std::string shutdown_args(std::string_view reason);

struct ContextInfo {
  std::string name;     // instance name (unique in the deployment)
  std::string type;     // registered component type
  std::string process;  // process name in the deployment
  std::string host;     // host name in the deployment ("" = this host)
  double rate_hz = 0.0;
  ExecutorKind executor = ExecutorKind::realtime;
  std::map<std::string, dds::QosProfile, std::less<>> qos_overrides;  // topic name -> profile
};

class ComponentContext {
 public:
  ComponentContext(ContextInfo info, dds::Participant& participant, const Clock& clock, StopToken& stop);

  const std::string& name() const { return info_.name; }
  const std::string& type() const { return info_.type; }
  const std::string& process() const { return info_.process; }
  const std::string& host() const { return info_.host; }
  double rate_hz() const { return info_.rate_hz; }
  ExecutorKind executor() const { return info_.executor; }
  bool lockstep() const { return info_.executor == ExecutorKind::lockstep; }
  dds::Participant& participant() { return participant_; }
  const Clock& clock() const { return clock_; }
  spdlog::logger& log() { return *logger_; }
  std::shared_ptr<spdlog::logger> logger() { return logger_; }

  // QoS options for a topic: profile override from the deployment, no deadline in lockstep.
  dds::QosOptions qos_for(std::string_view topic_name) const;

  // Endpoints made here are listed in the component's status (graph, deadline misses).
  template <class T>
  dds::Writer<T> writer(const dds::Topic<T>& topic) {
    dds::Writer<T> w(participant_, topic, qos_for(topic.name), info_.name);
    writes_.push_back(topic.name);
    return w;
  }
  template <class T>
  dds::Reader<T> reader(const dds::Topic<T>& topic) {
    dds::Reader<T> r(participant_, topic, qos_for(topic.name));
    reads_.push_back({topic.name, r.handle()});
    return r;
  }

  struct ReaderRef {
    std::string topic;
    dds_entity_t handle;
  };
  const std::vector<std::string>& writes() const { return writes_; }
  const std::vector<ReaderRef>& reads() const { return reads_; }

  // Ends the run of this component's executor (e.g. a trial is over).
  void request_stop(std::string_view reason) noexcept { stop_.request(reason); }

 private:
  ContextInfo info_;
  dds::Participant& participant_;
  const Clock& clock_;
  StopToken& stop_;
  std::shared_ptr<spdlog::logger> logger_;
  std::vector<std::string> writes_;
  std::vector<ReaderRef> reads_;
};

class Component {
 public:
  virtual ~Component() = default;

  // Reads parameters (unread keys are rejected after it returns) and creates endpoints.
  virtual void configure(ComponentContext& ctx, Params& params) = 0;
  virtual void activate() {}
  virtual void step(const TickInfo& tick) noexcept = 0;
  virtual void deactivate() {}
  virtual void shutdown() {}
  // Adds component-specific counters to the status sample (called at status rate).
  virtual void report(StatusReport& /*r*/) const noexcept {}
  virtual double default_rate_hz() const { return 1000.0; }
  virtual TickStage tick_stage() const { return TickStage::observer; }
};

}  // namespace sa::runtime
