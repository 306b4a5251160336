// `sa skill list/select/show` run as a user runs them, against a real-time graph in this
// process on a loopback DDS domain.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <string>
#include <thread>

#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/skill_library/skill_library_node.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa::runtime;

std::string sa_skill(const std::string& args) { return sa::test::sa_bin() + " skill " + args; }

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

TEST(SkillCli, ListPrintsBuiltinsPluginsAndParameters) {
  const auto r = sa::test::run_command(sa_skill(std::string("list --plugin-path ") + SA_TEST_PLUGIN_DIR), 30);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* s : {"wiggle 2.0.0 (default)", "spiral_search 1.0.0", "push 1.0.0", "none 1.0.0",
                        "test_square 0.1.0", "uses axes: rx,ry", "uses axes: x,y,z", "5 skills (4 built-in, 1 from plugins)"}) {
    EXPECT_TRUE(contains(r.output, s)) << "missing '" << s << "' in:\n" << r.output;
  }
  // A parameter row: name, default, min, max, unit.
  EXPECT_TRUE(contains(r.output, "angle_rx             -1         -1          5  deg")) << r.output;
  EXPECT_TRUE(contains(r.output, "pitch            0.0005          0      0.005  m")) << r.output;
  EXPECT_TRUE(contains(r.output, "offset_ry")) << r.output;

  // Without the plugin path the plugin is not listed; SA_SKILL_PATH finds it too.
  const auto bare = sa::test::run_command(sa_skill("list"), 30);
  EXPECT_FALSE(contains(bare.output, "test_square")) << bare.output;
  const auto env = sa::test::run_command(std::string("SA_SKILL_PATH=") + SA_TEST_PLUGIN_DIR + " " + sa_skill("list"), 30);
  EXPECT_TRUE(contains(env.output, "test_square 0.1.0")) << env.output;
}

TEST(SkillCli, CheckReportsAPluginsSkillsOrItsCrashAndListSurvivesACrashingPlugin) {
  const auto good = sa::test::run_command(sa_skill(std::string("check ") + SA_TEST_PLUGIN_DIR "/libsa_skill_test_square.so"), 30);
  EXPECT_EQ(good.exit_code, 0) << good.output;
  EXPECT_TRUE(contains(good.output, "libsa_skill_test_square.so: ok, 1 skill")) << good.output;
  EXPECT_TRUE(contains(good.output, "test_square 0.1.0")) << good.output;

  const auto bad =
      sa::test::run_command(sa_skill(std::string("check ") + SA_TEST_CRASHING_PLUGIN_DIR "/libsa_skill_crash_register.so"), 30);
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_TRUE(contains(bad.output, "crashed while loading or registering its skills (signal 11")) << bad.output;

  // Was exit 139 (the crash took sa down): now the built-ins and the good plugin, and a warning per crash.
  const auto list = sa::test::run_command(
      sa_skill(std::string("list --plugin-path ") + SA_TEST_CRASHING_PLUGIN_DIR + " --plugin-path " + SA_TEST_PLUGIN_DIR), 30);
  EXPECT_EQ(list.exit_code, 0) << list.output;
  EXPECT_TRUE(contains(list.output, "5 skills (4 built-in, 1 from plugins)")) << list.output;
  EXPECT_TRUE(contains(list.output, "libsa_skill_crash_register.so: crashed")) << list.output;
  EXPECT_TRUE(contains(list.output, "libsa_skill_crash_constructor.so: crashed")) << list.output;
}

TEST(SkillCli, ShowNamePrintsOneSkillsParametersWithUnits) {
  const auto r = sa::test::run_command(sa_skill("show wiggle"), 30);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "wiggle 2.0.0 (default)")) << r.output;
  EXPECT_TRUE(contains(r.output, "angle_ry             -1         -1          5  deg   rocking amplitude about EE y"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "f_rx                1.5          0         20  Hz")) << r.output;
  EXPECT_FALSE(contains(r.output, "spiral_search")) << r.output;
  const auto bad = sa::test::run_command(sa_skill("show wigle"), 30);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_TRUE(contains(bad.output, "unknown skill 'wigle'")) << bad.output;
}

TEST(SkillCli, SelectAndShowWithoutAGraphNameTheDomain) {
  const uint32_t d = sa::test::unique_domain();
  const auto r = sa::test::run_command(sa_skill("show --timeout 0.5 --domain " + std::to_string(d)), 30);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "in DDS domain " + std::to_string(d))) << r.output;
  const auto s = sa::test::run_command(sa_skill("select wiggle --timeout 0.5 --domain " + std::to_string(d)), 30);
  EXPECT_EQ(s.exit_code, 3) << s.output;
  EXPECT_TRUE(contains(s.output, "no skill_library is listening")) << s.output;
  const auto bad = sa::test::run_command(sa_skill("select wiggle --set angle_rx"), 30);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_TRUE(contains(bad.output, "expected key=value")) << bad.output;
}

// A real-time graph with a skill_library on a loopback domain, in a background thread.
class RunningGraph {
 public:
  explicit RunningGraph(uint32_t domain) {
    sa::skill_library::register_components(ComponentRegistry::instance());
    HostOptions o;
    o.install_signal_handlers = false;
    o.domain = sa::dds::default_domain_config(domain);
    host_ = std::make_unique<ProcessHost>(
        parse_deployment("name: t\nexecutor: realtime\ndomain: " + std::to_string(domain) +
                             "\nprocesses:\n  - name: p\n    components:\n"
                             "      - {type: skill_library, name: skills, params: {activation: always, plugin_paths: [" +
                             std::string(SA_TEST_PLUGIN_DIR) + "]}}\n",
                         "t.yaml"),
        "", o);
    host_->configure();
    wrench_ = std::make_unique<sa::dds::Reader<sa_msg_Wrench>>(host_->participant(), sa::dds::topics::skill_wrench());
    pose_ = std::make_unique<sa::dds::Writer<sa_msg_EePose>>(host_->participant(), sa::dds::topics::follower_ee_pose());
    thread_ = std::thread([this] { host_->run(); });
  }
  ~RunningGraph() {
    host_->stop_token().request("test done");
    thread_.join();
  }
  // Largest |m_x| of the skill wrench over `seconds` (sampled as it arrives).
  double max_abs_rx(double seconds) {
    double m = 0.0;
    int n = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      // The follower's tip stiffness, as follower_control publishes it: 1 Nm per 0.1 deg.
      sa_msg_EePose e{};
      e.tip_rot_stiffness[0] = e.tip_rot_stiffness[3] = 10.0 * 180.0 / std::numbers::pi;
      pose_->publish(e, 0);
      sa_msg_Wrench w{};
      if (wrench_->take_latest(w) > 0) {
        m = std::max(m, std::fabs(w.torque[0]));
        ++n;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
    EXPECT_GT(n, 100);
    return m;
  }

 private:
  std::unique_ptr<ProcessHost> host_;
  std::unique_ptr<sa::dds::Reader<sa_msg_Wrench>> wrench_;
  std::unique_ptr<sa::dds::Writer<sa_msg_EePose>> pose_;
  std::thread thread_;
};

TEST(SkillCli, SelectChangesTheAmplitudeOfTheRunningGraphAndShowReportsIt) {
  const uint32_t d = sa::test::unique_domain();
  RunningGraph graph(d);
  const std::string dom = " --domain " + std::to_string(d);
  // Default wiggle without a task: 0.1 deg at 1.5 Hz, through the stiffness the graph's
  // "follower" publishes (1 Nm per 0.1 deg); 0.8 s covers more than a period.
  EXPECT_NEAR(graph.max_abs_rx(0.8), 1.0, 0.01);

  const auto sel = sa::test::run_command(sa_skill("select wiggle --set angle_rx=0.12" + dom), 30);
  ASSERT_EQ(sel.exit_code, 0) << sel.output;
  EXPECT_TRUE(contains(sel.output, "updated skill wiggle 2.0.0")) << sel.output;
  EXPECT_TRUE(contains(sel.output, "angle_rx     = 0.12")) << sel.output;
  EXPECT_NEAR(graph.max_abs_rx(0.8), 1.2, 0.012);

  const auto show = sa::test::run_command(sa_skill("show" + dom), 30);
  ASSERT_EQ(show.exit_code, 0) << show.output;
  EXPECT_TRUE(contains(show.output, "skill wiggle 2.0.0")) << show.output;
  EXPECT_TRUE(contains(show.output, "angle_rx     = 0.12         deg   [-1, 5]  (default -1)")) << show.output;
  EXPECT_TRUE(contains(show.output, "available: wiggle, spiral_search, push, none, test_square")) << show.output;

  // Rejected: exit 1 with the reason; the skill keeps running with angle_rx = 0.12.
  const auto bad = sa::test::run_command(sa_skill("select wiggle --set angle_rx=9" + dom), 30);
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_TRUE(contains(bad.output, "angle_rx = 9 is out of range [-1, 5] deg")) << bad.output;

  // The plugin is selected at run time and its wrench appears.
  const auto plug = sa::test::run_command(sa_skill("select test_square --set a=0.7" + dom), 30);
  ASSERT_EQ(plug.exit_code, 0) << plug.output;
  EXPECT_TRUE(contains(plug.output, "switched to skill test_square 0.1.0")) << plug.output;
  EXPECT_NEAR(graph.max_abs_rx(0.3), 0.7, 1e-12);
}

}  // namespace
