// hosts: in deployment files and the DDS configuration generated from them.
#include <gtest/gtest.h>

#include <regex>

#include "sa/common/error.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa;

std::string two_hosts(const std::string& hosts, const std::string& extra = "", const std::string& procs = "") {
  return "name: t\nexecutor: realtime\n" + extra + "hosts:\n" + hosts +
         "processes:\n"
         "  - {name: a, host: leader, components: [{type: x}]}\n"
         "  - {name: b, host: follower, depends_on: [a], components: [{type: y}]}\n" +
         procs;
}

const std::string kHosts = "  - {name: leader, address: 198.18.0.1}\n  - {name: follower, address: 198.18.0.2}\n";

std::string error_of(const std::string& text) {
  try {
    runtime::parse_deployment(text, "f.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(DeploymentHosts, ParsesHostsAndAssignsProcesses) {
  const auto d = runtime::parse_deployment(two_hosts(kHosts), "f.yaml");
  ASSERT_EQ(d.hosts.size(), 2u);
  EXPECT_EQ(d.hosts[1].address, "198.18.0.2");
  ASSERT_EQ(d.processes_on("leader").size(), 1u);
  EXPECT_EQ(d.processes_on("leader")[0]->name, "a");
  ASSERT_EQ(d.processes_on("follower").size(), 1u);
  EXPECT_EQ(d.processes_on("follower")[0]->name, "b");
  EXPECT_EQ(d.processes[1].heartbeat_timeout_s, 3.0);
}

TEST(DeploymentHosts, RejectsBadHostEntries) {
  EXPECT_NE(error_of(two_hosts("  - {name: leader, address: 198.18.0.300}\n  - {name: follower, address: 1.2.3.4}\n"))
                .find("must be an IPv4 address"),
            std::string::npos);
  EXPECT_NE(error_of(two_hosts("  - {name: leader, interface: eth0}\n  - {name: follower, address: 1.2.3.4}\n"))
                .find("needs an address"),
            std::string::npos);
  // With multicast discovery an interface alone is enough.
  EXPECT_EQ(error_of(two_hosts("  - {name: leader, interface: eth0}\n  - {name: follower, interface: eth1}\n",
                               "multicast: true\n")),
            "");
  EXPECT_NE(error_of(two_hosts("  - {name: leader, address: 10.0.0.1}\n  - {name: follower, address: 10.0.0.1}\n"))
                .find("same address"),
            std::string::npos);
  EXPECT_NE(error_of(two_hosts(kHosts, "", "  - {name: c, host: elsewhere, components: [{type: z}]}\n"))
                .find("unknown host 'elsewhere'"),
            std::string::npos);
  EXPECT_NE(error_of(two_hosts(kHosts, "", "  - {name: c, components: [{type: z}]}\n")).find("needs a host"),
            std::string::npos);
  const std::string cycle = "name: t\nprocesses:\n"
                            "  - {name: a, depends_on: [c], components: [{type: x}]}\n"
                            "  - {name: b, depends_on: [a], components: [{type: x2}]}\n"
                            "  - {name: c, depends_on: [b], components: [{type: x3}]}\n";
  const std::string e = error_of(cycle);
  EXPECT_NE(e.find("cycle"), std::string::npos) << e;
  EXPECT_NE(error_of(two_hosts(kHosts, "", "  - {name: c, host: leader, heartbeat_timeout_s: 0.5, "
                                           "components: [{type: z}]}\n"))
                .find("heartbeat_timeout_s"),
            std::string::npos);
}

TEST(DeploymentHosts, GeneratedDdsConfigSelectsInterfaceAndListsPeers) {
  auto d = runtime::parse_deployment(two_hosts(kHosts, "domain: 7\n"), "f.yaml");
  d.domain = 7;  // independent of $SA_DOMAIN
  const std::string x = runtime::host_dds_xml(d, "follower");
  EXPECT_NE(x.find("<NetworkInterface address=\"198.18.0.2\"/>"), std::string::npos) << x;
  EXPECT_NE(x.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(x.find("<ParticipantIndex>auto</ParticipantIndex>"), std::string::npos);
  // Both hosts are peers (the other one, and this one for its own processes).
  EXPECT_NE(x.find("<Peer Address=\"198.18.0.1\"/>"), std::string::npos);
  EXPECT_NE(x.find("<Peer Address=\"198.18.0.2\"/>"), std::string::npos);
  // Cyclone's default port mapping (reference/cyclonedds.md): 7410 + 250 d + 2 i.
  const auto ports = runtime::dds_ports(d);
  EXPECT_EQ(ports.unicast_first, 7410 + 250 * 7);
  EXPECT_EQ(ports.unicast_last, 7411 + 250 * 7 + 2 * runtime::max_participant_index(d));
  EXPECT_NE(x.find(std::to_string(ports.unicast_first) + "-" + std::to_string(ports.unicast_last)), std::string::npos);

  auto with_if = runtime::parse_deployment(
      two_hosts("  - {name: leader, address: 198.18.0.1, interface: enp3s0}\n  - {name: follower, address: 198.18.0.2}\n",
                "multicast: true\n"),
      "f.yaml");
  const std::string y = runtime::host_dds_xml(with_if, "leader");
  EXPECT_NE(y.find("<NetworkInterface name=\"enp3s0\"/>"), std::string::npos) << y;
  EXPECT_NE(y.find("<AllowMulticast>true</AllowMulticast>"), std::string::npos);
  EXPECT_THROW(runtime::host_dds_xml(d, "nobody"), ConfigError);
}

TEST(DeploymentHosts, CycloneAcceptsTheGeneratedConfig) {
  // A "host" on the loopback address: the generated document must be valid Cyclone XML
  // (comments, namespace and all). Discovery across processes and namespaces is what
  // the two-host tests check.
  const std::string text = "name: t\nexecutor: realtime\nhosts:\n"
                           "  - {name: here, address: 127.0.0.1}\n  - {name: there, address: 127.0.0.2}\n"
                           "processes:\n  - {name: a, host: here, components: [{type: x}]}\n";
  auto d = runtime::parse_deployment(text, "f.yaml");
  d.domain = test::unique_domain();
  const dds::DomainConfig dc = runtime::host_domain_config(d, "here");
  ASSERT_FALSE(dc.xml.empty());
  dds::Participant p1(dc);
  dds::Participant p2(dc);
  dds::Writer<sa_msg_Event> w(p1, dds::topics::event());
  dds::Reader<sa_msg_Event> r(p2, dds::topics::event());
  EXPECT_TRUE(test::wait_for([&] { return w.matched_readers() >= 1 && r.matched_writers() >= 1; }, 10.0));
}

TEST(DeploymentHosts, ContentHashFollowsTheEffectiveConfiguration) {
  const std::string base = two_hosts(kHosts, "vars: {mode: shared}\n",
                                     "  - {name: c, host: leader, components: [{type: z, params: {m: '${mode}'}}]}\n");
  const auto a = runtime::parse_deployment(base, "f.yaml");
  const auto b = runtime::parse_deployment("# a comment\n" + base, "g.yaml");
  EXPECT_EQ(a.content_hash, b.content_hash) << "comments do not change what runs";
  const auto c = runtime::parse_deployment(base, "f.yaml", {{"mode", "bilateral"}});
  EXPECT_NE(a.content_hash, c.content_hash) << "--set values do";
  const auto unused = runtime::parse_deployment(two_hosts(kHosts, "vars: {mode: shared, other: x}\n",
                                                          "  - {name: c, host: leader, components: [{type: z, params: "
                                                          "{m: '${mode}'}}]}\n"),
                                                "f.yaml", {{"other", "y"}});
  const auto unused0 = runtime::parse_deployment(two_hosts(kHosts, "vars: {mode: shared, other: x}\n",
                                                           "  - {name: c, host: leader, components: [{type: z, params: "
                                                           "{m: '${mode}'}}]}\n"),
                                                 "f.yaml");
  EXPECT_EQ(unused.content_hash, unused0.content_hash) << "a variable nothing uses changes nothing that runs";
}

}  // namespace
