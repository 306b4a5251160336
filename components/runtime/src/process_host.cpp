#include "sa/runtime/process_host.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <limits>
#include <thread>

#include <spdlog/spdlog.h>

#include "sa/runtime/registry.hpp"

namespace sa::runtime {
namespace {

std::atomic<StopToken*> g_stop{nullptr};

void on_signal(int sig) {
  if (StopToken* s = g_stop.load()) s->request(sig == SIGINT ? "SIGINT" : "SIGTERM");
}

}  // namespace

RealtimeOptions realtime_options(const DeploymentSpec& d, const ProcessSpec& p) {
  RealtimeOptions o;
  o.deadline_miss_budget = d.deadline_miss_budget;
  if (!p.realtime) {
    o.fifo_priority = std::max(p.priority, 0);  // only if the process asks for it itself
    o.cpus = p.cpus;
    return o;
  }
  o.fifo_priority = p.priority >= 0 ? p.priority : d.fifo_priority;
  o.cpus = p.cpus.empty() ? d.cpus : p.cpus;
  o.lock_memory = d.lock_memory;
  o.required = d.realtime_required;
  return o;
}

namespace {

struct Placed {
  std::string name;
  double rate_hz;
  TickStage stage;
};

std::vector<Placed> placed(const ProcessSpec& p) {
  std::vector<Placed> out;
  for (const auto& c : p.components) {
    std::unique_ptr<Component> probe;
    try {
      probe = ComponentRegistry::instance().make(c.type);
    } catch (const ConfigError& e) {
      throw ConfigError(c.where + ": " + e.what());
    }
    out.push_back({c.name, c.rate_hz > 0 ? c.rate_hz : probe->default_rate_hz(), probe->tick_stage()});
  }
  // The executors' order: stage, then file order.
  std::stable_sort(out.begin(), out.end(), [](const Placed& a, const Placed& b) { return a.stage < b.stage; });
  return out;
}

std::string rate_text(double hz) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g Hz", hz);
  return b;
}

}  // namespace

std::string layout_text(const DeploymentSpec& d, const std::vector<const ProcessSpec*>& processes) {
  std::string out;
  if (d.executor == ExecutorKind::lockstep) {
    std::vector<Placed> all;
    for (const auto* p : processes) {
      for (auto& c : placed(*p)) all.push_back(std::move(c));
    }
    std::stable_sort(all.begin(), all.end(), [](const Placed& a, const Placed& b) { return a.stage < b.stage; });
    out = "lockstep, one process, one thread; tick order:";
    for (size_t i = 0; i < all.size(); ++i) out += (i ? " -> " : " ") + all[i].name;
    return out + "\n";
  }
  size_t width = 0;
  for (const auto* p : processes) width = std::max(width, p->name.size());
  for (const auto* p : processes) {
    const RealtimeOptions o = realtime_options(d, *p);
    std::string how = p->realtime ? "real time (" : "not real time (";
    how += o.fifo_priority > 0 ? "SCHED_FIFO " + std::to_string(o.fifo_priority) : "default scheduler";
    if (!o.cpus.empty()) {
      how += ", CPUs ";
      for (size_t i = 0; i < o.cpus.size(); ++i) how += (i ? "," : "") + std::to_string(o.cpus[i]);
    }
    how += o.lock_memory ? ", memory locked" : p->realtime ? "" : ", no locking";
    how += o.required ? ", required" : "";
    how += ")";
    std::string threads;
    std::vector<double> rates;
    const auto comps = placed(*p);
    for (const auto& c : comps) {
      if (std::find(rates.begin(), rates.end(), c.rate_hz) == rates.end()) rates.push_back(c.rate_hz);
    }
    std::sort(rates.rbegin(), rates.rend());
    for (double hz : rates) {
      threads += (threads.empty() ? "" : "; ") + rate_text(hz) + ":";
      bool first = true;
      for (const auto& c : comps) {
        if (c.rate_hz != hz) continue;
        threads += (first ? " " : " -> ") + c.name;
        first = false;
      }
    }
    out += "  " + p->name + std::string(width - p->name.size() + 2, ' ') + how + "  " + threads + "\n";
  }
  return out;
}

void install_stop_signals(StopToken& stop) {
  g_stop.store(&stop);
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

ProcessHost::ProcessHost(DeploymentSpec spec, std::string process, HostOptions options)
    : spec_(std::move(spec)), process_(std::move(process)), options_(std::move(options)) {
  if (!process_.empty() && !spec_.find_process(process_)) {
    throw ConfigError(spec_.file + ": no process named '" + process_ + "'");
  }
  if (spec_.executor == ExecutorKind::lockstep) {
    lockstep_ = std::make_unique<LockstepExecutor>(sim_, stop_, spec_.tick_ns);
  }
}

ProcessHost::~ProcessHost() {
  deactivate_all();
  for (auto it = runners_.rbegin(); it != runners_.rend(); ++it) (*it)->shutdown();
  runners_.clear();
}

const Clock& ProcessHost::clock() const {
  if (spec_.executor == ExecutorKind::lockstep) return sim_;
  return wall_;
}

const ProcessSpec& ProcessHost::process_spec() const {
  static const ProcessSpec kWhole;  // every process in one: the deployment's own set-up
  const ProcessSpec* p = process_.empty() ? nullptr : spec_.find_process(process_);
  return p ? *p : kWhole;
}

ComponentRunner* ProcessHost::find(std::string_view name) {
  for (auto& r : runners_) {
    if (r->name() == name) return r.get();
  }
  return nullptr;
}

void ProcessHost::configure() {
  dds::DomainConfig dc;
  if (options_.domain) {
    dc = *options_.domain;
  } else if (spec_.executor == ExecutorKind::lockstep) {
    dc.domain_id = spec_.domain;
    dc.isolated = true;
  } else {
    dc = dds::default_domain_config(spec_.domain);
  }
  // Cyclone's receive and timed-event threads start with the participant and inherit this
  // thread's policy: just below the real-time loops (in every process, the non-real-time
  // ones one lower still), so that samples between processes are not held up behind
  // ordinary work on a loaded machine. They only queue samples (no listeners), so their
  // share of the CPU stays small; the components of a non-real-time process still run on
  // the default scheduler.
  const bool fifo_threads = spec_.executor == ExecutorKind::realtime && spec_.fifo_priority > 2;
  if (fifo_threads) {
    sched_param sp{};
    sp.sched_priority = spec_.fifo_priority - (process_spec().realtime ? 1 : 2);
    pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);  // refusals are reported by the loops
  }
  participant_ = std::make_unique<dds::Participant>(dc);
  if (fifo_threads) {
    sched_param sp{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  }

  auto& registry = ComponentRegistry::instance();
  for (const auto& p : spec_.processes) {
    if (!process_.empty() && p.name != process_) continue;
    for (const auto& c : p.components) {
      std::unique_ptr<Component> component;
      try {
        component = registry.make(c.type);
      } catch (const ConfigError& e) {
        throw ConfigError(c.where + ": " + e.what());
      }
      ContextInfo info;
      info.name = c.name;
      info.type = c.type;
      info.process = p.name;
      info.host = p.host;
      info.rate_hz = c.rate_hz > 0 ? c.rate_hz : component->default_rate_hz();
      info.executor = spec_.executor;
      info.qos_overrides = spec_.qos_overrides;
      for (const auto& [k, v] : c.qos_overrides) info.qos_overrides[k] = v;
      Params params(c.params, "component '" + c.name + "' (" + c.type + ")", spec_.file);
      auto runner = std::make_unique<ComponentRunner>(std::move(component), std::move(info), std::move(params),
                                                      *participant_, clock(), stop_);
      runner->configure();
      if (lockstep_) lockstep_->add(*runner);
      runners_.push_back(std::move(runner));
    }
  }
  if (runners_.empty()) throw ConfigError(spec_.file + ": no components to run in process '" + process_ + "'");
}

void ProcessHost::activate_all() {
  if (active_) return;
  for (auto& r : runners_) r->activate();
  active_ = true;
}

void ProcessHost::deactivate_all() noexcept {
  if (!active_) return;
  for (auto it = runners_.rbegin(); it != runners_.rend(); ++it) (*it)->deactivate();
  active_ = false;
}

uint64_t ProcessHost::run_ticks(uint64_t n) {
  if (!lockstep_) throw RuntimeError("run_ticks needs a lockstep deployment");
  activate_all();
  return lockstep_->run(n);
}

std::string ProcessHost::run() {
  if (options_.install_signal_handlers) install_stop_signals(stop_);
  activate_all();
  if (lockstep_) {
    uint64_t max_ticks = std::numeric_limits<uint64_t>::max();
    if (options_.duration_s) {
      max_ticks = static_cast<uint64_t>(*options_.duration_s * 1e9 / static_cast<double>(spec_.tick_ns) + 0.5);
    }
    lockstep_->run(max_ticks);
    if (!stop_.requested()) stop_.request("duration reached");
  } else {
    std::thread timer;
    if (options_.duration_s) {
      timer = std::thread([this] {
        const int64_t end = monotonic_now_ns() + s_to_ns(*options_.duration_s);
        while (!stop_.requested() && monotonic_now_ns() < end) {
          timespec ts{0, 10'000'000};
          nanosleep(&ts, nullptr);
        }
        stop_.request("duration reached");
      });
    }
    RealtimeExecutor exec(stop_, realtime_options(spec_, process_spec()));
    for (auto& r : runners_) exec.add(*r);
    try {
      exec.run();
    } catch (...) {
      stop_.request("real-time set-up refused");
      if (timer.joinable()) timer.join();
      deactivate_all();
      throw;
    }
    setups_ = exec.setups();
    if (timer.joinable()) timer.join();
  }
  deactivate_all();
  return stop_.reason();
}

}  // namespace sa::runtime
