#include "sa/runtime/deployment.hpp"

#include <gtest/gtest.h>

namespace {

using sa::runtime::parse_deployment;

std::string error_of(const std::string& text, std::map<std::string, std::string> vars = {}) {
  try {
    parse_deployment(text, "deployment/t.yaml", vars);
  } catch (const sa::ConfigError& e) {
    return e.what();
  }
  return "";
}

const char* kGood = R"(name: t
executor: lockstep
vars:
  mode: bilateral
processes:
  - name: p
    components:
      - type: test_chirp
        params: {mode: "${mode}"}   # ${nosuch} in a comment is left alone
      - type: test_echo
        name: echo
        rate_hz: 500
)";

TEST(Deployment, ParsesProcessesComponentsAndVars) {
  auto d = parse_deployment(kGood, "deployment/t.yaml", {{"mode", "shared"}});
  EXPECT_EQ(d.name, "t");
  EXPECT_EQ(d.executor, sa::runtime::ExecutorKind::lockstep);
  ASSERT_EQ(d.processes.size(), 1u);
  ASSERT_EQ(d.processes[0].components.size(), 2u);
  EXPECT_EQ(d.processes[0].components[0].name, "test_chirp");
  EXPECT_EQ(d.processes[0].components[0].params["mode"].as<std::string>(), "shared");
  EXPECT_EQ(d.processes[0].components[1].rate_hz, 500);
  EXPECT_EQ(d.processes[0].components[1].where, "deployment/t.yaml:10");
  // The hash covers the substituted text: another mode is another deployment.
  EXPECT_NE(d.content_hash, parse_deployment(kGood, "x", {}).content_hash);
}

TEST(Deployment, ErrorsSayFileLineAndWhat) {
  EXPECT_NE(error_of("name: t\nprocesses:\n  - name: p\n    components:\n      - type: a\n        rate_hz: -3\n")
                .find("deployment/t.yaml:6: rate_hz must be in (0, 10000]"),
            std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesess: []\n").find("deployment/t.yaml:2: unknown key 'procesess'"),
            std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesses: [\n").find("YAML syntax error"), std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesses:\n  - name: p\n    components: []\n").find("non-empty components"),
            std::string::npos);
  EXPECT_NE(error_of(kGood, {{"nope", "1"}}).find("--set nope: no such variable"), std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesses:\n  - name: p\n    components:\n      - type: a\n        params:\n          x: ${y}\n")
                .find("deployment/t.yaml:7: unknown variable ${y}"),
            std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesses:\n  - name: p\n    depends_on: [q]\n    components: [{type: a}]\n")
                .find("unknown process 'q'"),
            std::string::npos);
  EXPECT_NE(error_of("name: t\nexecutor: fast\nprocesses: []\n").find("must be realtime or lockstep"),
            std::string::npos);
  EXPECT_NE(error_of("- just\n- a list\n").find("must be a YAML map"), std::string::npos);
}

TEST(Deployment, HostsRequireProcessesToNameOne) {
  const char* text = R"(name: two
hosts:
  - {name: leader, address: 198.18.0.1}
  - {name: follower, address: 198.18.0.2}
processes:
  - name: a
    host: leader
    components: [{type: x}]
  - name: b
    components: [{type: y}]
)";
  EXPECT_NE(error_of(text).find("needs a host"), std::string::npos);
}

}  // namespace

TEST(Deployment, DisabledProcessesLeaveTheGraphAndTheirDependents) {
  const char* text = R"(name: t
vars:
  recording: "false"
processes:
  - name: viewer
    depends_on: [logger, sim]
    components: [{type: a}]
  - name: logger
    enabled: ${recording}
    depends_on: [sim]
    components: [{type: b}]
  - name: sim
    components: [{type: c}]
)";
  auto off = parse_deployment(text, "deployment/t.yaml", {});
  ASSERT_EQ(off.processes.size(), 2u);
  EXPECT_EQ(off.processes[0].name, "viewer");
  EXPECT_EQ(off.processes[1].name, "sim");
  EXPECT_EQ(off.processes[0].depends_on, std::vector<std::string>{"sim"}) << "a disabled dependency is dropped";
  auto on = parse_deployment(text, "deployment/t.yaml", {{"recording", "true"}});
  ASSERT_EQ(on.processes.size(), 3u);
  EXPECT_EQ(on.processes[0].depends_on, (std::vector<std::string>{"logger", "sim"}));
  EXPECT_NE(error_of(text, {{"recording", "maybe"}}).find("deployment/t.yaml:9: enabled must be true or false"),
            std::string::npos)
      << error_of(text, {{"recording", "maybe"}});
}
