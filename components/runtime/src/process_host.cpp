#include "sa/runtime/process_host.hpp"

#include <csignal>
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
  participant_ = std::make_unique<dds::Participant>(dc);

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
    RealtimeExecutor exec(stop_, RealtimeOptions{spec_.fifo_priority, spec_.cpus});
    for (auto& r : runners_) exec.add(*r);
    exec.run();
    if (timer.joinable()) timer.join();
  }
  deactivate_all();
  return stop_.reason();
}

}  // namespace sa::runtime
