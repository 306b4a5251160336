// Tick order within a composed process: whatever order the deployment lists them in, the
// components of one loop thread step sensing -> state understanding -> allocator -> skill
// -> control every period (equal stages in file order), under both executors.
#include <gtest/gtest.h>

#include <mutex>

#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa::runtime;

std::mutex g_mutex;
std::vector<std::pair<uint64_t, std::string>> g_steps;  // (tick index, component name)

class Probe final : public Component {
 public:
  explicit Probe(TickStage stage) : stage_(stage) {}
  void configure(ComponentContext& ctx, sa::Params&) override { name_ = ctx.name(); }
  void step(const TickInfo& t) noexcept override {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_steps.emplace_back(t.index, name_);
  }
  TickStage tick_stage() const override { return stage_; }

 private:
  TickStage stage_;
  std::string name_;
};

void register_probes() {
  auto& r = ComponentRegistry::instance();
  const std::pair<const char*, TickStage> stages[] = {
      {"probe_sensing", TickStage::sensing},     {"probe_understanding", TickStage::state_understanding},
      {"probe_allocator", TickStage::allocator}, {"probe_skill", TickStage::skill},
      {"probe_control", TickStage::control},     {"probe_observer", TickStage::observer}};
  for (const auto& [name, stage] : stages) {
    r.add({name, "tick order probe", [s = stage] { return std::make_unique<Probe>(s); }});
  }
}

// Listed out of order on purpose; two control components keep their file order.
std::string deployment(const std::string& executor) {
  return "name: t\nexecutor: " + executor + "\ndomain: " + std::to_string(sa::test::unique_domain()) +
         "\nprocesses:\n  - name: follower\n    components:\n"
         "      - {type: probe_control, name: control_a}\n"
         "      - {type: probe_observer, name: observer}\n"
         "      - {type: probe_skill, name: skill}\n"
         "      - {type: probe_sensing, name: sensing}\n"
         "      - {type: probe_control, name: control_b}\n"
         "      - {type: probe_allocator, name: allocator}\n"
         "      - {type: probe_understanding, name: understanding}\n";
}

const std::vector<std::string> kExpected = {"sensing", "understanding", "allocator", "skill",
                                            "control_a", "control_b", "observer"};

// Every complete tick in the log steps the components in kExpected order.
void expect_order(size_t min_ticks) {
  std::map<uint64_t, std::vector<std::string>> ticks;
  for (const auto& [index, name] : g_steps) ticks[index].push_back(name);
  size_t complete = 0;
  for (const auto& [index, names] : ticks) {
    if (names.size() < kExpected.size()) continue;  // the run stopped inside this tick
    ++complete;
    ASSERT_EQ(names, kExpected) << "tick " << index;
  }
  EXPECT_GE(complete, min_ticks);
}

TEST(TickOrder, ComposedRealtimeProcessStepsInStageOrder) {
  register_probes();
  g_steps.clear();
  HostOptions o;
  o.install_signal_handlers = false;
  o.duration_s = 0.3;
  ProcessHost host(parse_deployment(deployment("realtime"), "t.yaml"), "follower", o);
  host.configure();
  host.run();
  std::lock_guard<std::mutex> lock(g_mutex);
  expect_order(50);
}

TEST(TickOrder, LockstepStepsInStageOrder) {
  register_probes();
  g_steps.clear();
  HostOptions o;
  o.install_signal_handlers = false;
  ProcessHost host(parse_deployment(deployment("lockstep"), "t.yaml"), "", o);
  host.configure();
  host.run_ticks(20);
  expect_order(20);
}

TEST(TickOrder, LayoutListsEachThreadInTickOrder) {
  register_probes();
  const DeploymentSpec d = parse_deployment(deployment("realtime"), "t.yaml");
  const std::string text = layout_text(d, {&d.processes.front()});
  EXPECT_NE(text.find("1000 Hz: sensing -> understanding -> allocator -> skill -> control_a -> control_b -> observer"),
            std::string::npos)
      << text;
}

}  // namespace
