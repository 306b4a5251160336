#include "sa/runtime/deployment.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "sa/common/yaml.hpp"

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
  EXPECT_EQ(d.processes[0].components[1].where, "deployment/t.yaml:10:9");
  // The hash covers the substituted text: another mode is another deployment.
  EXPECT_NE(d.content_hash, parse_deployment(kGood, "x", {}).content_hash);
}

TEST(Deployment, ErrorsSayFileLineColumnAndWhat) {
  EXPECT_NE(error_of("name: t\nprocesses:\n  - name: p\n    components:\n      - type: a\n        rate_hz: -3\n")
                .find("deployment/t.yaml:6:18: rate_hz must be in (0, 10000]"),
            std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesess: []\n").find("deployment/t.yaml:2:1: unknown key 'procesess'"),
            std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesses: [\n").find("YAML syntax error"), std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesses:\n  - name: p\n    components: []\n").find("non-empty components"),
            std::string::npos);
  EXPECT_NE(error_of(kGood, {{"nope", "1"}}).find("--set nope: no such variable"), std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesses:\n  - name: p\n    components:\n      - type: a\n        params:\n          x: ${y}\n")
                .find("deployment/t.yaml:7:14: unknown variable ${y}"),
            std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesses:\n  - name: p\n    depends_on: [q]\n    components: [{type: a}]\n")
                .find("unknown process 'q'"),
            std::string::npos);
  EXPECT_NE(error_of("name: t\nexecutor: fast\nprocesses: []\n").find("must be realtime or lockstep"),
            std::string::npos);
  EXPECT_NE(error_of("- just\n- a list\n").find("must be a YAML map"), std::string::npos);
}

// The "billion laughs" of YAML: nine levels of nine aliases, 342 bytes, 9^9 scalars expanded.
std::string alias_bomb() {
  std::string t = "a: &a [\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\"]\n";
  for (char c = 'b'; c <= 'i'; ++c) {
    const char p = static_cast<char>(c - 1);
    t += std::string(1, c) + ": &" + c + " [";
    for (int k = 0; k < 9; ++k) t += std::string(k ? "," : "") + "*" + p;
    t += "]\n";
  }
  return t;
}

TEST(Deployment, AnAliasBombIsRefusedAtOnceWithItsPlace) {
  const std::string bomb = alias_bomb();
  EXPECT_EQ(bomb.size(), 342u);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = error_of(bomb);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(took_s, 1.0);
  // Expanded node counts per level: 10, 91, 820, 7381, 66430 (1 + 9 x the level below),
  // 74738 in all with the root map and five keys; the first alias of line 6 passes 100000.
  EXPECT_NE(e.find("deployment/t.yaml:6:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML aliases expand this document to more than 100000 nodes"), std::string::npos) << e;
  // The same through any YAML file the project reads (task files, parameters).
  EXPECT_THROW(sa::parse_yaml(bomb, "x.yaml"), sa::ConfigError);
}

TEST(Deployment, OrdinaryAliasesStillWork) {
  const auto d = parse_deployment(R"(name: t
processes:
  - name: p
    components:
      - {type: a, params: &common {gain: 2, mode: x}}
      - {type: b, params: *common}
)",
                                  "deployment/t.yaml");
  ASSERT_EQ(d.processes[0].components.size(), 2u);
  EXPECT_EQ(d.processes[0].components[1].params["gain"].as<int>(), 2);
}

TEST(Deployment, AScalarDependsOnIsAOneElementListAndItsErrorsAreKept) {
  const std::string head = "name: t\nprocesses:\n  - name: leader\n    components: [{type: a}]\n"
                           "  - name: follower\n    depends_on: ";
  const auto d = parse_deployment(head + "leader\n    components: [{type: b}]\n", "deployment/t.yaml");
  EXPECT_EQ(d.processes[1].depends_on, std::vector<std::string>{"leader"});
  // An unknown name and a cycle written as scalars are errors at the depends_on value (line 6, column 17).
  const std::string unknown = error_of(head + "nosuch\n    components: [{type: b}]\n");
  EXPECT_NE(unknown.find("deployment/t.yaml:6:17: depends_on: unknown process 'nosuch' (processes: leader, follower)"),
            std::string::npos)
      << unknown;
  const std::string cycle = error_of(
      "name: t\nprocesses:\n  - name: a\n    depends_on: b\n    components: [{type: x}]\n"
      "  - name: b\n    depends_on: a\n    components: [{type: y}]\n");
  EXPECT_NE(cycle.find("depends_on has a cycle: a -> b -> a"), std::string::npos) << cycle;
  EXPECT_NE(cycle.find("deployment/t.yaml:7:17"), std::string::npos) << cycle;  // where the cycle closes
  EXPECT_NE(error_of(head + "{leader: 1}\n    components: [{type: b}]\n")
                .find("deployment/t.yaml:6:17: depends_on must be a process name or a list of them"),
            std::string::npos);
}

TEST(Deployment, YamlCppConversionErrorsCarryFileLineAndColumn) {
  const std::string procs = "processes:\n  - name: p\n    components: [{type: a}]\n";
  EXPECT_NE(error_of("name: t\nmulticast: maybe\n" + procs).find("deployment/t.yaml:2:12: multicast must be true or false"),
            std::string::npos)
      << error_of("name: t\nmulticast: maybe\n" + procs);
  const std::string complex = error_of("name: t\n? [a, b]\n: 1\n" + procs);
  EXPECT_NE(complex.find("deployment/t.yaml:2:3: a key must be a plain name"), std::string::npos) << complex;
  const std::string nested = error_of("name: t\nvars: {? {x: 1} : 2}\n" + procs);
  EXPECT_NE(nested.find("deployment/t.yaml:2:"), std::string::npos) << nested;
  EXPECT_NE(nested.find("a key must be a plain name"), std::string::npos) << nested;
  const std::string syntax = error_of("name: t\nprocesses: [\n");
  EXPECT_NE(syntax.find("deployment/t.yaml:3:1: "), std::string::npos) << syntax;
}

TEST(Deployment, RealtimeRangesAreCheckedAtLoad) {
  const std::string procs = "processes:\n  - name: p\n    components: [{type: a}]\n";
  auto rt = [&](const std::string& body) { return error_of("name: t\nrealtime: " + body + "\n" + procs); };
  EXPECT_NE(rt("{priority: 100000}").find("deployment/t.yaml:2:22: priority must be 0 (default scheduler) or a SCHED_FIFO priority in 1..99"),
            std::string::npos)
      << rt("{priority: 100000}");
  EXPECT_NE(rt("{priority: -1}").find("priority must be 0"), std::string::npos);
  EXPECT_NE(rt("{cpus: [-1, 9999]}").find("deployment/t.yaml:2:19: cpu -1 must be in 0..1023"), std::string::npos)
      << rt("{cpus: [-1, 9999]}");
  EXPECT_NE(rt("{cpus: [0, 9999]}").find("cpu 9999 must be in 0..1023"), std::string::npos);
  EXPECT_NE(rt("{cpus: [1, 1]}").find("cpu 1 is listed twice"), std::string::npos);
  EXPECT_NE(rt("{cpus: 3}").find("cpus must be a list"), std::string::npos);
  EXPECT_NE(rt("{priority: 1.5}").find("priority must be an integer"), std::string::npos);
  const auto ok = parse_deployment("name: t\nrealtime: {priority: 80, cpus: [2, 3]}\n" + procs, "deployment/t.yaml");
  EXPECT_EQ(ok.fifo_priority, 80);
  EXPECT_EQ(ok.cpus, (std::vector<int>{2, 3}));
  // Durations and rates: NaN is not in any range.
  EXPECT_NE(error_of("name: t\nprocesses:\n  - name: p\n    restart_backoff_s: .nan\n    components: [{type: a}]\n")
                .find("restart_backoff_s must be in [0, 600]"),
            std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesses:\n  - name: p\n    components: [{type: a, rate_hz: .inf}]\n")
                .find("rate_hz must be in (0, 10000]"),
            std::string::npos);
  EXPECT_NE(error_of("name: t\nlockstep: {tick_ms: .nan}\n" + procs).find("tick_ms must be in (0, 100]"),
            std::string::npos);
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
  EXPECT_NE(error_of(text, {{"recording", "maybe"}}).find("deployment/t.yaml:9:14: enabled must be true or false"),
            std::string::npos)
      << error_of(text, {{"recording", "maybe"}});
}
