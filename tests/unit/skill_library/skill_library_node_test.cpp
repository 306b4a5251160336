// The skill_library component in lockstep through real DDS topics: run-time swaps, plugin
// selection, rejection, activation by eta, and exact skill attribution together with
// the autonomy allocator.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "sa/autonomy_allocator/autonomy_allocator_node.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/skill_library/builtin_skills.hpp"
#include "sa/skill_library/skill_library.hpp"
#include "sa/skill_library/skill_library_node.hpp"
#include "sa/test/node_rig.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa::runtime;
constexpr double kPi = std::numbers::pi;

void register_all() {
  sa::skill_library::register_components(ComponentRegistry::instance());
  sa::autonomy_allocator::register_components(ComponentRegistry::instance());
}

DeploymentSpec spec(const std::string& components) {
  return parse_deployment("name: t\nexecutor: lockstep\ndomain: " + std::to_string(sa::test::unique_domain()) +
                              "\nprocesses:\n  - name: p\n    components:\n" + components,
                          "t.yaml");
}

HostOptions options() { return sa::test::test_host_options(); }

struct EventRecord {
  std::string kind, detail;
  int64_t stamp_ns;
};

// Test-side endpoints on the host's participant.
struct Probe {
  static sa::dds::QosOptions lockstep() { return sa::test::lockstep_qos(); }
  explicit Probe(ProcessHost& host)
      : wrench(host.participant(), sa::dds::topics::skill_wrench(), lockstep()),
        status(host.participant(), sa::dds::topics::skill_status(), lockstep()),
        events(host.participant(), sa::dds::topics::event(), lockstep()),
        level(host.participant(), sa::dds::topics::autonomy_level(), lockstep()),
        command(host.participant(), sa::dds::topics::skill_command(), lockstep()),
        eta(host.participant(), sa::dds::topics::autonomy_level(), lockstep()),
        contact(host.participant(), sa::dds::topics::contact_state(), lockstep()),
        pose(host.participant(), sa::dds::topics::follower_ee_pose(), lockstep()) {
    // The follower's tip stiffness, as follower_control publishes it: 180/pi Nm/rad about
    // both axes, so that the wiggle's torque in Nm reads as its angle in degrees.
    sa_msg_EePose e{};
    e.tip_rot_stiffness[0] = e.tip_rot_stiffness[3] = 180.0 / kPi;
    EXPECT_TRUE(pose.publish(e, 0));
  }

  void select(const std::string& skill, const std::vector<std::pair<std::string, double>>& params, uint64_t id) {
    sa_msg_SkillCommand c{};
    sa::copy_string(c.skill, skill);
    std::vector<sa_msg_Parameter> p(params.size());
    for (size_t i = 0; i < params.size(); ++i) {
      sa::copy_string(p[i].key, params[i].first);
      p[i].value = params[i].second;
    }
    c.params._buffer = p.data();
    c.params._length = c.params._maximum = static_cast<uint32_t>(p.size());
    c.params._release = false;
    c.request_id = id;
    ASSERT_TRUE(command.publish(c, 0));
  }
  // The newest skill wrench as (f, m).
  std::array<double, 6> latest() {
    sa_msg_Wrench w{};
    EXPECT_GT(wrench.take_latest(w), 0);
    last_wrench_stamp = w.header.stamp_ns;
    return {w.force[0], w.force[1], w.force[2], w.torque[0], w.torque[1], w.torque[2]};
  }
  std::vector<EventRecord> take_events() {
    std::vector<EventRecord> out;
    events.take_each([&](const sa_msg_Event& e, const dds_sample_info_t&) {
      out.push_back({e.kind, e.detail, e.header.stamp_ns});
    });
    return out;
  }
  struct Status {
    std::string skill;
    uint64_t hash = 0;
    std::map<std::string, double> params;
    std::vector<std::string> available;
    int64_t stamp_ns = 0;
  };
  std::optional<Status> take_status() {
    std::optional<Status> s;
    status.take_each([&](const sa_msg_SkillStatus& m, const dds_sample_info_t&) {
      Status x;
      x.skill = m.skill;
      x.hash = m.params_hash;
      x.stamp_ns = m.header.stamp_ns;
      for (uint32_t i = 0; i < m.params._length; ++i) x.params[m.params._buffer[i].key] = m.params._buffer[i].value;
      for (uint32_t i = 0; i < m.available._length; ++i) x.available.emplace_back(m.available._buffer[i]);
      s = x;
    });
    return s;
  }
  void publish_eta(double value) {
    sa_msg_AutonomyLevel l{};
    l.eta = value;
    ASSERT_TRUE(eta.publish(l, 0));
  }

  sa::dds::Reader<sa_msg_Wrench> wrench;
  sa::dds::Reader<sa_msg_SkillStatus> status;
  sa::dds::Reader<sa_msg_Event> events;
  sa::dds::Reader<sa_msg_AutonomyLevel> level;
  sa::dds::Writer<sa_msg_SkillCommand> command;
  sa::dds::Writer<sa_msg_AutonomyLevel> eta;
  sa::dds::Writer<sa_msg_ContactState> contact;
  sa::dds::Writer<sa_msg_EePose> pose;
  int64_t last_wrench_stamp = 0;
};

// Default wiggle at time t since activation: (rx, ry).
// Without a task the angle is the lower bound (kWiggleMinAngleDeg); degrees read as Nm here.
double wiggle_rx(double t, double a = sa::skill_library::kWiggleMinAngleDeg) { return a * std::sin(2 * kPi * 1.5 * t); }
double wiggle_ry(double t) { return sa::skill_library::kWiggleMinAngleDeg * std::sin(2 * kPi * 2.0 * t + kPi / 2); }

const EventRecord* find_event(const std::vector<EventRecord>& ev, const std::string& kind, uint64_t id) {
  const std::string key = "request_id=" + std::to_string(id) + " ";
  for (const auto& e : ev) {
    if (e.kind == kind && e.detail.rfind(key, 0) == 0) return &e;
  }
  return nullptr;
}
// The pointer points into `ev`: a temporary would leave it dangling (ASan found one).
const EventRecord* find_event(std::vector<EventRecord>&&, const std::string&, uint64_t) = delete;

TEST(SkillLibraryNode, SwapToSpiralAndBackTakesEffectWithinTwoTicksWithoutRestart) {
  register_all();
  ProcessHost host(spec("      - {type: skill_library, name: skills, params: {activation: always}}\n"), "", options());
  host.configure();
  Probe probe(host);
  host.run_ticks(100);  // ticks at 0 .. 99 ms: wiggle from t = 0
  auto f = probe.latest();
  EXPECT_NEAR(f[3], wiggle_rx(0.099), 1e-12);
  EXPECT_NEAR(f[4], wiggle_ry(0.099), 1e-12);
  auto st = probe.take_status();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->skill, "wiggle");
  EXPECT_EQ(st->available, (std::vector<std::string>{"wiggle", "spiral_search", "push", "none"}));

  probe.select("spiral_search", {}, 11);
  host.run_ticks(1);  // tick 100 ms: command taken and staged; wiggle still runs
  f = probe.latest();
  EXPECT_NEAR(f[3], wiggle_rx(0.100), 1e-12);
  EXPECT_EQ(f[2], 0.0);
  host.run_ticks(1);  // tick 101 ms: spiral_search from t = 0 (radius 0, push 8 N)
  f = probe.latest();
  EXPECT_EQ(f[0], 0.0);
  EXPECT_EQ(f[1], 0.0);
  EXPECT_EQ(f[2], 8.0);
  EXPECT_EQ(f[3], 0.0);
  EXPECT_EQ(f[4], 0.0);
  host.run_ticks(250);  // up to 351 ms: t = 0.25 s, a quarter revolution
  f = probe.latest();
  const double r = 0.5e-3 * 0.25;  // pitch * revolutions
  EXPECT_NEAR(f[0], 2000.0 * r * std::cos(2 * kPi * 0.25), 1e-9);
  EXPECT_NEAR(f[1], 2000.0 * r * std::sin(2 * kPi * 0.25), 1e-9);
  auto ev = probe.take_events();
  const EventRecord* sw = find_event(ev, "skill_switch", 11);
  ASSERT_NE(sw, nullptr);
  EXPECT_NE(sw->detail.find("skill=spiral_search"), std::string::npos) << sw->detail;
  EXPECT_NE(sw->detail.find("switched=1"), std::string::npos) << sw->detail;
  EXPECT_EQ(sw->stamp_ns, 101 * sa::kNsPerMs);  // the tick from which it runs
  st = probe.take_status();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->skill, "spiral_search");
  EXPECT_EQ(st->stamp_ns, 101 * sa::kNsPerMs);

  probe.select("wiggle", {}, 12);
  host.run_ticks(2);  // 352 staged, 353 wiggle from t = 0
  f = probe.latest();
  EXPECT_NEAR(f[3], 0.0, 1e-12);
  EXPECT_NEAR(f[4], wiggle_ry(0.0), 1e-12);
  EXPECT_EQ(f[2], 0.0);
  host.run_ticks(40);
  f = probe.latest();
  EXPECT_NEAR(f[3], wiggle_rx(0.040), 1e-12);
  const auto events = probe.take_events();
  EXPECT_NE(find_event(events, "skill_switch", 12), nullptr);
  // Nothing restarted: one activation, every tick stepped.
  EXPECT_EQ(host.find("skills")->ticks(), 100u + 2 + 250 + 2 + 40);
  EXPECT_EQ(host.find("skills")->state(), sa_msg_STATE_ACTIVE);
}

TEST(SkillLibraryNode, ParameterChangeOfTheRunningSkillKeepsItsClock) {
  register_all();
  ProcessHost host(spec("      - {type: skill_library, name: skills, params: {activation: always}}\n"), "", options());
  host.configure();
  Probe probe(host);
  host.run_ticks(300);
  const uint64_t h0 = probe.take_status()->hash;
  probe.select("wiggle", {{"angle_rx", 1.2}}, 5);  // sa skill select wiggle --set angle_rx=1.2
  host.run_ticks(2);                          // ticks 300 (staged), 301 (runs)
  auto f = probe.latest();
  EXPECT_NEAR(f[3], wiggle_rx(0.301, 1.2), 1e-12);
  EXPECT_NEAR(f[4], wiggle_ry(0.301), 1e-12);
  const auto st = probe.take_status();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->params.at("angle_rx"), 1.2);
  EXPECT_NE(st->hash, h0);
  const auto events = probe.take_events();
  const EventRecord* sw = find_event(events, "skill_switch", 5);
  ASSERT_NE(sw, nullptr);
  EXPECT_NE(sw->detail.find("switched=0"), std::string::npos) << sw->detail;
  EXPECT_NE(sw->detail.find("set=angle_rx:1.2"), std::string::npos) << sw->detail;
}

TEST(SkillLibraryNode, InvalidRequestsAreRejectedAndTheSkillKeepsRunning) {
  register_all();
  ProcessHost host(spec("      - {type: skill_library, name: skills, params: {activation: always}}\n"), "", options());
  host.configure();
  Probe probe(host);
  host.run_ticks(10);
  probe.select("spiral", {}, 21);
  probe.select("wiggle", {{"angle_rx", 50.0}}, 22);
  probe.select("push", {{"forse", 3.0}}, 23);
  host.run_ticks(3);
  const auto ev = probe.take_events();
  const EventRecord* a = find_event(ev, "skill_rejected", 21);
  const EventRecord* b = find_event(ev, "skill_rejected", 22);
  const EventRecord* c = find_event(ev, "skill_rejected", 23);
  ASSERT_TRUE(a && b && c);
  EXPECT_NE(a->detail.find("reason=unknown skill 'spiral' (known: wiggle, spiral_search, push, none"),
            std::string::npos)
      << a->detail;
  EXPECT_NE(b->detail.find("reason=angle_rx = 50 is out of range [-1, 5] deg"), std::string::npos) << b->detail;
  EXPECT_NE(c->detail.find("reason=unknown parameter 'forse' for skill push"), std::string::npos) << c->detail;
  EXPECT_EQ(find_event(ev, "skill_switch", 21), nullptr);
  const auto f = probe.latest();
  EXPECT_NEAR(f[3], wiggle_rx(0.012), 1e-12);  // unchanged wiggle
  const auto st = probe.take_status();          // only the one from activation
  ASSERT_TRUE(st);
  EXPECT_EQ(st->skill, "wiggle");
  EXPECT_EQ(st->stamp_ns, 0);
}

TEST(SkillLibraryNode, PluginIsListedAndSelectedAtRunTime) {
  register_all();
  ProcessHost host(spec(std::string("      - {type: skill_library, name: skills, params: {activation: always, "
                                    "plugin_paths: [") +
                        SA_TEST_PLUGIN_DIR + "]}}\n"),
                   "", options());
  host.configure();
  Probe probe(host);
  host.run_ticks(5);
  const auto st = probe.take_status();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->available.back(), "test_square");
  probe.select("test_square", {{"a", 0.8}, {"offset_ry", 0.25}}, 31);
  host.run_ticks(2 + 100);  // runs from tick 6 ms; 100 ms later: first half-period (+a)
  auto f = probe.latest();
  EXPECT_EQ(f[3], 0.8);
  EXPECT_EQ(f[4], 0.25);
  host.run_ticks(200);  // t = 0.3 s: second half-period of the 2 Hz square wave
  f = probe.latest();
  EXPECT_EQ(f[3], -0.8);
  const auto events = probe.take_events();
  const EventRecord* sw = find_event(events, "skill_switch", 31);
  ASSERT_NE(sw, nullptr);
  EXPECT_NE(sw->detail.find("version=0.1.0"), std::string::npos) << sw->detail;
}

TEST(SkillLibraryNode, IsActiveWhileEtaIsPositiveAndRestartsOnActivation) {
  register_all();
  ProcessHost host(spec("      - {type: skill_library, name: skills}\n"), "", options());
  host.configure();
  Probe probe(host);
  host.run_ticks(50);
  for (double v : probe.latest()) EXPECT_EQ(v, 0.0);  // eta never arrived: idle
  probe.publish_eta(0.3);
  host.run_ticks(1);  // tick 50 ms: active, t = 0
  auto f = probe.latest();
  EXPECT_NEAR(f[4], wiggle_ry(0.0), 1e-12);  // f_ff itself is not scaled by eta
  host.run_ticks(99);                        // tick 149 ms: t = 0.099 s
  f = probe.latest();
  EXPECT_NEAR(f[3], wiggle_rx(0.099), 1e-12);
  probe.publish_eta(0.0);
  host.run_ticks(1);
  for (double v : probe.latest()) EXPECT_EQ(v, 0.0);
  probe.publish_eta(1.0);
  host.run_ticks(11);  // active again from 151 ms; 161 ms: t = 0.010 s
  f = probe.latest();
  EXPECT_NEAR(f[3], wiggle_rx(0.010), 1e-12);
}

TEST(SkillLibraryNode, ConfigurationErrorsNameTheProblem) {
  register_all();
  auto configure_error = [](const std::string& params) {
    ProcessHost host(spec("      - {type: skill_library, name: skills, params: {" + params + "}}\n"), "", options());
    try {
      host.configure();
    } catch (const sa::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(configure_error("skill: wigle").find("unknown skill 'wigle' (known: wiggle, spiral_search, push, none"),
            std::string::npos);
  EXPECT_NE(configure_error("skills: {wiggle: {angle_rx: 9}}").find("angle_rx = 9 is out of range [-1, 5] deg"),
            std::string::npos);
  EXPECT_NE(configure_error("skills: {wiggle: {angle_rx: 1}, push: {fource: 3}}").find("unknown parameter 'fource'"),
            std::string::npos);
  EXPECT_NE(configure_error("plugins: [missing]").find("libsa_skill_missing.so"), std::string::npos);
  EXPECT_NE(configure_error("activation: sometimes").find("activation"), std::string::npos);
  // Starting parameters from the deployment are used.
  ProcessHost host(spec("      - {type: skill_library, name: skills, params: {activation: always, skill: push, "
                        "skills: {push: {force: 4.5}}}}\n"),
                   "", options());
  host.configure();
  Probe probe(host);
  host.run_ticks(1);
  EXPECT_EQ(probe.latest()[2], 4.5);
}

// Every tick, the AutonomyLevel names the skill whose wrench the skill library published in
// that tick (same stamp), whichever of the two runs first.
void attribution_holds(bool allocator_first) {
  register_all();
  const std::string alloc = "      - {type: autonomy_allocator, name: alloc, params: {ramp_s: 0}}\n";
  const std::string skills = "      - {type: skill_library, name: skills, params: {activation: always}}\n";
  ProcessHost host(spec(allocator_first ? alloc + skills : skills + alloc), "", options());
  host.configure();
  Probe probe(host);
  sa::skill_library::SkillCatalog catalog;
  const auto& push = *catalog.find("push");
  const auto& wiggle = *catalog.find("wiggle");
  std::vector<double> wiggle_defaults;
  for (const auto& p : wiggle.params) wiggle_defaults.push_back(p.default_value);
  const uint64_t h_push10 = sa::skill_library::params_hash(push, std::vector<double>{10.0, 0.0});
  const uint64_t h_push3 = sa::skill_library::params_hash(push, std::vector<double>{3.0, 0.0});
  const uint64_t h_wiggle = sa::skill_library::params_hash(wiggle, wiggle_defaults);
  int switches_seen = 0;
  std::string previous;
  for (int k = 0; k < 60; ++k) {
    sa_msg_ContactState cs{};
    cs.phase = sa_msg_PHASE_RIM;
    cs.lateral_force = 10.0;
    probe.contact.publish(cs, 0);
    if (k == 20) probe.select("push", {}, 41);
    if (k == 21) probe.select("push", {{"force", 3.0}}, 42);  // parameter change: new hash
    if (k == 40) probe.select("wiggle", {}, 43);
    host.run_ticks(1);
    sa_msg_AutonomyLevel level{};
    ASSERT_GT(probe.level.take_latest(level), 0);
    const auto f = probe.latest();
    ASSERT_EQ(level.header.stamp_ns, probe.last_wrench_stamp);
    const std::string skill = level.skill;
    ASSERT_TRUE(skill == "wiggle" || skill == "push") << "tick " << k << ": '" << skill << "'";
    if (skill == "push") {
      ASSERT_TRUE(f[2] == 10.0 || f[2] == 3.0) << "tick " << k;
      EXPECT_EQ(level.skill_params_hash, f[2] == 10.0 ? h_push10 : h_push3) << "tick " << k;
      EXPECT_EQ(f[3], 0.0) << "tick " << k;
    } else {
      EXPECT_EQ(f[2], 0.0) << "tick " << k;
      EXPECT_EQ(level.skill_params_hash, h_wiggle) << "tick " << k;
    }
    EXPECT_EQ(level.eta, 1.0) << "tick " << k;
    if (!previous.empty() && skill != previous) ++switches_seen;
    previous = skill;
  }
  EXPECT_EQ(switches_seen, 2);
}

TEST(SkillAttribution, ExactWhenTheAllocatorRunsFirst) { attribution_holds(true); }
TEST(SkillAttribution, ExactWhenTheSkillLibraryRunsFirst) { attribution_holds(false); }

}  // namespace
