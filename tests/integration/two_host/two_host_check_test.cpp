// Two hosts in two network namespaces: pre-flight across them. Different deployment
// files refuse the start on both hosts with a message that says which host runs
// what; `--check` on one host alone prints every item with a verdict; the generated
// DDS configuration of each host.
#include <fstream>
#include <regex>

#include "two_host_support.hpp"

namespace {

using namespace sa;
using two_host_test::HostLauncher;

TEST(TwoHostCheck, MismatchedDeploymentFilesRefuseTheStartOnBothHosts) {
  SA_REQUIRE_NETNS();
  preflight::NetnsPair pair("sah");
  const std::string dir = test::temp_dir("two-host-mismatch");
  // The follower host's copy differs in one parameter (what a stale copy on the other PC looks like).
  std::string text = test::read_file(two_host_test::deployment_path());
  const std::string from = "time_limit_s: \"60\"";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "time_limit_s: \"61\"");
  const std::string other = dir + "/follower_copy.yaml";
  std::ofstream(other) << text;
  const uint32_t domain = test::unique_domain();
  HostLauncher leader(pair.name(0), two_host_test::deployment_path() + " --host leader --peer-timeout 30",
                      dir + "/leader.log", domain);
  HostLauncher follower(pair.name(1), other + " --host follower --peer-timeout 30", dir + "/follower.log", domain);
  const int rl = leader.wait_exit(45);
  const int rf = follower.wait_exit(45);
  const std::string ol = leader.output(), of = follower.output();
  EXPECT_EQ(rl, 3) << ol;
  EXPECT_EQ(rf, 3) << of;
  // Which host has which file and hash, on both sides.
  const std::regex on_leader(
      "deployment mismatch: this host 'leader' runs sim_two_host.yaml \\(sim_two_host, hash [0-9a-f]{16}\\), host "
      "'follower' runs follower_copy.yaml \\(sim_two_host, hash [0-9a-f]{16}\\)");
  const std::regex on_follower(
      "deployment mismatch: this host 'follower' runs follower_copy.yaml \\(sim_two_host, hash [0-9a-f]{16}\\), host "
      "'leader' runs sim_two_host.yaml");
  EXPECT_TRUE(std::regex_search(ol, on_leader)) << ol;
  EXPECT_TRUE(std::regex_search(of, on_follower)) << of;
  EXPECT_NE(ol.find("refusing to start"), std::string::npos);
  // Nothing was started.
  EXPECT_EQ(ol.find("started process"), std::string::npos) << ol;
  EXPECT_EQ(of.find("started process"), std::string::npos) << of;
}

TEST(TwoHostCheck, CheckOnOneHostPrintsEachItemAndFailsOnTheMissingPeer) {
  SA_REQUIRE_NETNS();
  preflight::NetnsPair pair("sah");
  const std::string dir = test::temp_dir("two-host-check");
  // No --host: the launcher finds its host by the address configured in its namespace.
  HostLauncher leader(pair.name(0), two_host_test::deployment_path() + " --check --peer-timeout 2",
                      dir + "/leader.log", test::unique_domain());
  const int rc = leader.wait_exit(60);
  const std::string out = leader.output();
  EXPECT_EQ(rc, 3) << out;
  EXPECT_NE(out.find("pre-flight for 'sim_two_host' on host 'leader'"), std::string::npos) << out;
  const std::regex item("\\n  (PASS|WARN|FAIL|SKIP)  ([a-z -]+[a-z])  ");
  std::map<std::string, std::string> verdict;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), item); it != std::sregex_iterator(); ++it) {
    verdict[(*it)[2]] = (*it)[1];
  }
  for (const char* name : {"deployment", "network", "dds config", "real-time", "cpu governor", "qos"}) {
    EXPECT_TRUE(verdict.count(name)) << name << "\n" << out;
  }
  EXPECT_EQ(verdict["network"], "PASS") << out;
  EXPECT_EQ(verdict["qos"], "PASS") << out;
  EXPECT_EQ(verdict["peer follower"], "FAIL") << out;
  EXPECT_NE(out.find("no answer from host 'follower' (198.18.0.2)"), std::string::npos) << out;
}

TEST(TwoHostCheck, PrintsEachHostsGeneratedDdsConfig) {
  const auto l = test::run_command(test::sa_bin() + " launch " + two_host_test::deployment_path() +
                                       " --host leader --print-dds-config",
                                   30, false);
  EXPECT_EQ(l.exit_code, 0);
  EXPECT_NE(l.output.find("<NetworkInterface address=\"198.18.0.1\"/>"), std::string::npos) << l.output;
  EXPECT_NE(l.output.find("<Peer Address=\"198.18.0.2\"/>"), std::string::npos);
  EXPECT_NE(l.output.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  const auto f = test::run_command(test::sa_bin() + " launch " + two_host_test::deployment_path() +
                                       " --host follower --print-dds-config",
                                   30, false);
  EXPECT_NE(f.output.find("<NetworkInterface address=\"198.18.0.2\"/>"), std::string::npos) << f.output;
}

}  // namespace
