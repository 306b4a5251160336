// The autonomy_allocator component in lockstep through DDS: eta and reason on the topic,
// on/off events, the manual override through the command topic, stale input.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sa/autonomy_allocator/autonomy_allocator_node.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/test/node_rig.hpp"

namespace {

using namespace sa::runtime;

using sa::test::lockstep_qos;

DeploymentSpec spec(const std::string& params = "") {
  sa::autonomy_allocator::register_components(ComponentRegistry::instance());
  return sa::test::single_component_spec("autonomy_allocator", "alloc", params);
}

HostOptions options() { return sa::test::test_host_options(); }

struct Probe {
  explicit Probe(ProcessHost& h)
      : contact(h.participant(), sa::dds::topics::contact_state(), lockstep_qos()),
        command(h.participant(), sa::dds::topics::command(), lockstep_qos()),
        level(h.participant(), sa::dds::topics::autonomy_level(), lockstep_qos()),
        events(h.participant(), sa::dds::topics::event(), lockstep_qos()) {}

  // n ticks with lateral force F published before each; returns the last level.
  sa_msg_AutonomyLevel run(ProcessHost& h, int n, double F, bool publish = true) {
    sa_msg_AutonomyLevel l{};
    for (int k = 0; k < n; ++k) {
      if (publish) {
        sa_msg_ContactState cs{};
        cs.phase = sa_msg_PHASE_RIM;
        cs.lateral_force = F;
        cs.near_hole = true;
        contact.publish(cs, 0);
      }
      h.run_ticks(1);
      EXPECT_GT(level.take_latest(l), 0);  // published every tick
    }
    return l;
  }
  void send(const std::string& target, const std::string& verb, const std::string& args, uint64_t id) {
    ASSERT_TRUE(sa::test::send_command(command, target, verb, args, id));
  }
  std::vector<std::pair<std::string, std::string>> take_events() { return sa::test::take_events(events); }

  sa::dds::Writer<sa_msg_ContactState> contact;
  sa::dds::Writer<sa_msg_Command> command;
  sa::dds::Reader<sa_msg_AutonomyLevel> level;
  sa::dds::Reader<sa_msg_Event> events;
};

TEST(AutonomyAllocatorNode, EtaFollowsTheLateralForceWithReasonsAndEvents) {
  ProcessHost host(spec(), "", options());  // defaults: f_on 4, f_off 2, ramp 50 ms
  host.configure();
  Probe p(host);
  auto l = p.run(host, 10, 1.0);
  EXPECT_EQ(l.eta, 0.0);
  EXPECT_STREQ(l.reason, "lateral_force_below_f_on");
  EXPECT_STREQ(l.skill, "");  // no skill library in this graph
  l = p.run(host, 25, 6.0);
  EXPECT_NEAR(l.eta, 0.5, 1e-12);  // half-way up the 50 ms ramp
  EXPECT_STREQ(l.reason, "lateral_force_above_f_on");
  l = p.run(host, 100, 6.0);
  EXPECT_EQ(l.eta, 1.0);
  l = p.run(host, 400, 0.5);
  EXPECT_EQ(l.eta, 0.0);
  const auto ev = p.take_events();
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].first, "autonomy");
  EXPECT_EQ(ev[0].second.rfind("eta_target=1 reason=lateral_force_above_f_on", 0), 0u) << ev[0].second;
  EXPECT_EQ(ev[1].second.rfind("eta_target=0 reason=lateral_force_below_f_on", 0), 0u) << ev[1].second;
}

TEST(AutonomyAllocatorNode, ManualOverrideThroughTheCommandTopic) {
  ProcessHost host(spec("ramp_s: 0"), "", options());
  host.configure();
  Probe p(host);
  p.send("autonomy_allocator", "override", "eta=1", 7);  // by type
  auto l = p.run(host, 2, 0.0);
  EXPECT_EQ(l.eta, 1.0);
  EXPECT_STREQ(l.reason, "override_on");
  p.send("alloc", "override", "eta=0", 8);  // by name: off despite a large force
  l = p.run(host, 2, 10.0);
  EXPECT_EQ(l.eta, 0.0);
  EXPECT_STREQ(l.reason, "override_off");
  p.send("someone_else", "override", "eta=1", 9);  // not for us
  p.send("*", "override", "eta=2", 10);           // out of range
  l = p.run(host, 2, 10.0);
  EXPECT_EQ(l.eta, 0.0);
  p.send("*", "override", "eta=auto", 11);
  l = p.run(host, 2, 10.0);
  EXPECT_EQ(l.eta, 1.0);
  EXPECT_STREQ(l.reason, "lateral_force_above_f_on");
  int acks = 0, rejected = 0;
  for (const auto& [kind, detail] : p.take_events()) {
    if (kind == "override") ++acks;
    if (kind == "command_rejected") {
      ++rejected;
      EXPECT_EQ(detail.rfind("request_id=10 ", 0), 0u) << detail;
      EXPECT_NE(detail.find("reason=eta must be a number in [0, 1] or auto"), std::string::npos) << detail;
    }
  }
  EXPECT_EQ(acks, 3);
  EXPECT_EQ(rejected, 1);
}

TEST(AutonomyAllocatorNode, StaleContactStateTurnsEtaOff) {
  ProcessHost host(spec("ramp_s: 0, stale_timeout_ms: 30"), "", options());
  host.configure();
  Probe p(host);
  auto l = p.run(host, 1, 0.0, false);
  EXPECT_STREQ(l.reason, "no_contact_state");
  l = p.run(host, 20, 8.0);
  EXPECT_EQ(l.eta, 1.0);
  l = p.run(host, 29, 0.0, false);  // 29 ms without contact state: still within the timeout
  EXPECT_EQ(l.eta, 1.0);
  l = p.run(host, 2, 0.0, false);  // 31 ms
  EXPECT_EQ(l.eta, 0.0);
  EXPECT_STREQ(l.reason, "stale_contact_state");
}

TEST(AutonomyAllocatorNode, ThresholdPolicyAndParameterErrors) {
  ProcessHost host(spec("policy: threshold, f_on: 3"), "", options());
  host.configure();
  Probe p(host);
  EXPECT_EQ(p.run(host, 1, 3.5).eta, 1.0);
  EXPECT_EQ(p.run(host, 1, 2.9).eta, 0.0);
  ProcessHost bad(spec("f_on: 3, f_off: 4"), "", options());
  EXPECT_THROW(bad.configure(), sa::ConfigError);
  ProcessHost typo(spec("policy: paper"), "", options());
  EXPECT_THROW(typo.configure(), sa::ConfigError);
}

}  // namespace
