// The state_understanding component in lockstep through DDS: contact state every tick,
// phase and first-contact events, the task from the topic or a file, stale input, resets.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/task/task.hpp"
#include "sa/state_understanding/state_understanding_node.hpp"
#include "sa/test/node_rig.hpp"

namespace {

using namespace sa::runtime;

using sa::test::lockstep_qos;

DeploymentSpec spec(const std::string& params = "") {
  sa::state_understanding::register_components(ComponentRegistry::instance());
  return sa::test::single_component_spec("state_understanding", "su", params);
}

HostOptions options() { return sa::test::test_host_options(); }

struct Probe {
  explicit Probe(ProcessHost& h)
      : pose(h.participant(), sa::dds::topics::follower_ee_pose(), lockstep_qos()),
        wrench(h.participant(), sa::dds::topics::follower_ee_wrench(), lockstep_qos()),
        task(h.participant(), sa::dds::topics::task(), lockstep_qos()),
        event_out(h.participant(), sa::dds::topics::event(), lockstep_qos()),
        command(h.participant(), sa::dds::topics::command(), lockstep_qos()),
        state(h.participant(), sa::dds::topics::contact_state(), lockstep_qos()),
        events(h.participant(), sa::dds::topics::event(), lockstep_qos()) {}

  // Peg pointing down, tip `height` above the plane of the mouth at lateral offset dx (m).
  void publish_pose(double dx, double height) {
    sa_msg_EePose p{};
    p.position[0] = hole.x() + dx;
    p.position[1] = hole.y();
    p.position[2] = hole.z() + height;
    p.quaternion[0] = 1.0;  // (x, y, z, w) = rotation by pi about x
    ASSERT_TRUE(pose.publish(p, 0));
  }
  void publish_wrench(double fx, double fy, double fz) {
    sa_msg_Wrench w{};
    w.force[0] = fx;
    w.force[1] = fy;
    w.force[2] = fz;
    ASSERT_TRUE(wrench.publish(w, 0));
  }
  void publish_task() {
    sa_msg_TaskDescription t{};
    sa::copy_string(t.name, "C");
    t.shape = sa_msg_SHAPE_CIRCLE;
    t.peg_size[0] = 0.040;
    t.peg_length = 0.05;
    t.clearance = 0.07e-3;
    t.hole_depth = 0.03;
    t.success_depth = 0.025;
    t.hole_position[0] = 0.5;
    t.hole_position[2] = 0.1;
    t.hole_quaternion[3] = 1.0;
    ASSERT_TRUE(task.publish(t, 0));
  }
  int take_states(sa_msg_ContactState& last) {
    int n = 0;
    state.take_each([&](const sa_msg_ContactState& s, const dds_sample_info_t&) {
      last = s;
      ++n;
    });
    return n;
  }
  std::vector<std::pair<std::string, std::string>> take_events() { return sa::test::take_events(events); }

  Eigen::Vector3d hole{0.5, 0.0, 0.1};  // mouth centre in O (the published task's)
  sa::dds::Writer<sa_msg_EePose> pose;
  sa::dds::Writer<sa_msg_Wrench> wrench;
  sa::dds::Writer<sa_msg_TaskDescription> task;
  sa::dds::Writer<sa_msg_Event> event_out;
  sa::dds::Writer<sa_msg_Command> command;
  sa::dds::Reader<sa_msg_ContactState> state;
  sa::dds::Reader<sa_msg_Event> events;
};

// n ticks with the same pose and wrench published before each (publish = false: no
// input). Returns in how many of them a contact state was published; `last` gets the newest.
int hold(ProcessHost& h, Probe& p, int n, double dx, double height, double fx, double fy, double fz,
         sa_msg_ContactState& last, bool publish = true) {
  int published = 0;
  for (int k = 0; k < n; ++k) {
    if (publish) {
      p.publish_pose(dx, height);
      p.publish_wrench(fx, fy, fz);
    }
    h.run_ticks(1);
    published += p.take_states(last) > 0 ? 1 : 0;  // control QoS keeps only the newest
  }
  return published;
}

TEST(StateUnderstandingNode, PublishesEveryTickAndReportsPhaseAndFirstContact) {
  ProcessHost host(spec(), "", options());
  host.configure();
  Probe probe(host);
  sa_msg_ContactState s{};
  host.run_ticks(5);
  EXPECT_EQ(probe.take_states(s), 0);  // no pose or wrench yet: nothing to say
  probe.publish_task();
  EXPECT_EQ(hold(host, probe, 50, 0.03, 0.02, 0, 0, 0, s), 50);  // free, 20 mm above, beside the hole
  EXPECT_EQ(s.phase, sa_msg_PHASE_FREE);
  EXPECT_NEAR(s.depth, -0.02, 1e-12);
  EXPECT_FALSE(s.first_contact);
  EXPECT_EQ(hold(host, probe, 100, 0.002, 0.0, 4.0, 3.0, -6.0, s), 100);  // at the rim, pressing sideways
  EXPECT_EQ(s.phase, sa_msg_PHASE_RIM);
  EXPECT_NEAR(s.lateral_force, 5.0, 1e-6);
  EXPECT_NEAR(s.axial_force, 6.0, 1e-6);
  EXPECT_NEAR(s.lateral_offset, 0.002, 1e-12);
  EXPECT_TRUE(s.near_hole);
  EXPECT_TRUE(s.first_contact);
  const auto ev = probe.take_events();
  int phase_events = 0, first = 0;
  for (const auto& [kind, detail] : ev) {
    if (kind == "phase") {
      ++phase_events;
      EXPECT_EQ(detail.rfind("from=free to=rim ", 0), 0u) << detail;
    }
    if (kind == "first_contact") ++first;
  }
  EXPECT_EQ(phase_events, 1);
  EXPECT_EQ(first, 1);

  // A trial_start event clears the latch (and the phase restarts from free).
  sa_msg_Event start{};
  sa::copy_string(start.kind, "trial_start");
  probe.event_out.publish(start, 0);
  hold(host, probe, 1, 0.03, 0.02, 0, 0, 0, s);
  EXPECT_FALSE(s.first_contact);
  // So does a reset command addressed to the component.
  hold(host, probe, 50, 0.002, 0.0, 4.0, 3.0, -6.0, s);
  ASSERT_TRUE(s.first_contact);
  ASSERT_TRUE(sa::test::send_command(probe.command, "su", "reset"));
  hold(host, probe, 1, 0.03, 0.02, 0, 0, 0, s);
  EXPECT_FALSE(s.first_contact);
}

TEST(StateUnderstandingNode, StaleInputStopsThePublicationUntilItReturns) {
  ProcessHost host(spec("stale_timeout_ms: 20"), "", options());
  host.configure();
  Probe probe(host);
  sa_msg_ContactState s{};
  EXPECT_EQ(hold(host, probe, 10, 0.0, 0.01, 0, 0, 0, s), 10);
  // Inputs stop: published while they are at most 20 ms old, then silent.
  EXPECT_EQ(hold(host, probe, 40, 0.0, 0.01, 0, 0, 0, s, false), 20);
  EXPECT_EQ(hold(host, probe, 10, 0.0, 0.01, 0, 0, 0, s, false), 0);
  EXPECT_EQ(hold(host, probe, 5, 0.0, 0.01, 0, 0, 0, s), 5);
}

TEST(StateUnderstandingNode, TaskFromAFileWithoutTheTopic) {
  ProcessHost host(spec("task: C"), "", options());
  host.configure();
  Probe probe(host);
  sa_msg_ContactState s{};
  // 12 mm below the mouth of sim/tasks/C.yaml's hole (vertical axis), on axis.
  const sa::task::Task task = sa::task::load_task("C");
  ASSERT_NEAR(task.O_T_H.linear().col(2).z(), 1.0, 1e-12) << "this test assumes task C's hole axis is vertical";
  probe.hole = task.O_T_H.translation();
  EXPECT_EQ(hold(host, probe, 20, 0.0, -0.012, 0.5, 0.0, -3.0, s), 20);
  EXPECT_NEAR(s.depth, 0.012, 1e-9);
  EXPECT_EQ(s.phase, sa_msg_PHASE_INSERTING);
}

TEST(StateUnderstandingNode, BadParametersAreConfigurationErrors) {
  ProcessHost a(spec("contact_force_on: 1, contact_force_off: 3"), "", options());
  EXPECT_THROW(a.configure(), sa::ConfigError);
  ProcessHost b(spec("task: no_such_task"), "", options());
  EXPECT_THROW(b.configure(), sa::ConfigError);
  ProcessHost c(spec("debounce: 1"), "", options());
  EXPECT_THROW(c.configure(), sa::ConfigError);
}

}  // namespace
