// Acceptance: while `sa launch deployment/sim_teleop.yaml` runs the simulation graph (real
// time, own domain), `sa topic list`, `sa topic echo sa/follower/ee_wrench --count 3`,
// `sa topic hz sa/leader/joint_state` and `sa graph` give the expected output.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <regex>
#include <sstream>

#include "sa/test/support.hpp"

namespace {

using sa::test::CommandResult;

class InspectorSim : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    domain_ = sa::test::unique_domain();
    log_ = sa::test::temp_dir("inspector-sim") + "/launch.log";
    launch_ = new sa::test::Background("SA_DOMAIN=" + std::to_string(domain_) + " " + sa::test::sa_bin() + " launch " +
                                           sa::test::source_dir() +
                                           "/deployment/sim_teleop.yaml --duration 40 --status-interval 0 2>&1",
                                       log_);
  }
  static void TearDownTestSuite() {
    launch_->stop(SIGINT, 15.0);
    delete launch_;
  }
  static CommandResult sa(const std::string& args, double timeout_s = 30.0, bool merge = false) {
    return sa::test::run_command(sa::test::sa_bin() + " " + args + " --domain " + std::to_string(domain_), timeout_s,
                                 merge);
  }
  static std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  }
  static uint32_t domain_;
  static std::string log_;
  static sa::test::Background* launch_;
};

uint32_t InspectorSim::domain_ = 0;
std::string InspectorSim::log_;
sa::test::Background* InspectorSim::launch_ = nullptr;

// One test so that the order (and the deployment's start-up, waited for by the first
// command) is fixed.
TEST_F(InspectorSim, ListEchoHzAndGraphAgainstTheSimulation) {
  // echo waits (--wait) for the deployment to come up and its writer to be discovered.
  const CommandResult echo = sa("topic echo sa/follower/ee_wrench --count 3 --json --wait 20 --timeout 20");
  ASSERT_EQ(echo.exit_code, 0) << echo.output << "\nlaunch log:\n" << sa::test::read_file(log_);
  const auto samples = lines(echo.output);
  ASSERT_EQ(samples.size(), 3u) << echo.output;
  double prev = 0;
  for (const auto& s : samples) {
    const YAML::Node n = YAML::Load(s);
    EXPECT_EQ(n["header"]["source"].as<std::string>(), "follower_control");
    EXPECT_GT(n["header"]["seq"].as<double>(), prev);
    prev = n["header"]["seq"].as<double>();
    ASSERT_EQ(n["force"].size(), 3u);
    ASSERT_EQ(n["torque"].size(), 3u);
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(std::isfinite(n["force"][i].as<double>()));
      EXPECT_LT(std::fabs(n["force"][i].as<double>()), 1000.0) << "a plausible contact force, N";
    }
  }

  const CommandResult list = sa("topic list");
  ASSERT_EQ(list.exit_code, 0) << list.output;
  for (const char* t : {"sa/leader/joint_state", "sa/follower/ee_wrench", "sa/follower/robot_state",
                        "sa/leader/robot_state", "sa/follower/torque_command", "sa/status"}) {
    EXPECT_NE(list.output.find(std::string("\n") + t + " "), std::string::npos) << t << "\n" << list.output;
  }
  EXPECT_TRUE(std::regex_search(list.output, std::regex("\nsa/leader/joint_state +sa::msg::JointState +1 +[1-9]")))
      << "one writer (leader_control), read by follower_control\n" << list.output;
  std::smatch status_line;
  ASSERT_TRUE(std::regex_search(list.output, status_line, std::regex("\nsa/status +sa::msg::ComponentStatus +([0-9]+) ")))
      << list.output;
  EXPECT_GE(std::stoi(status_line[1]), 5) << "every component of the deployment reports status\n" << list.output;
  EXPECT_EQ(list.output.find("QoS MISMATCH"), std::string::npos) << list.output;

  const CommandResult hz = sa("topic hz sa/leader/joint_state --duration 3");
  ASSERT_EQ(hz.exit_code, 0) << hz.output;
  std::smatch m;
  const std::string last = lines(hz.output).back();
  ASSERT_TRUE(std::regex_search(last, m, std::regex("([0-9.]+) Hz"))) << hz.output;
  // The leader loop runs at 1 kHz on the wall clock; on a loaded 2-core machine it skips
  // periods (its own overruns, not the inspector's error: the inspector's accuracy is
  // checked against a publisher with a known rate in inspector_cli_test).
  EXPECT_GT(std::stod(m[1]), 500.0) << hz.output;
  EXPECT_LT(std::stod(m[1]), 1010.0) << hz.output;

  const CommandResult graph = sa("graph");
  ASSERT_EQ(graph.exit_code, 0) << graph.output;
  for (const char* c : {"follower_sim", "follower_control", "leader_sim", "scripted_hand", "leader_control"}) {
    EXPECT_TRUE(std::regex_search(graph.output, std::regex(std::string("\n") + c + " +" + c + " +\\S+ +\\S+\\[[0-9]+\\] +ACTIVE ")))
        << c << "\n" << graph.output;
  }
  EXPECT_NE(graph.output.find("    writes sa/leader/torque_command, sa/leader/joint_state"), std::string::npos)
      << graph.output;
  const CommandResult dot = sa("graph --dot");
  ASSERT_EQ(dot.exit_code, 0) << dot.output;
  EXPECT_NE(dot.output.find("\"c:leader_control\" -> \"t:sa/leader/joint_state\";"), std::string::npos) << dot.output;
  EXPECT_NE(dot.output.find("\"t:sa/leader/joint_state\" -> \"c:follower_control\";"), std::string::npos) << dot.output;
}

}  // namespace
