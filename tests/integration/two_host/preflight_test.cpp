// Pre-flight pieces: the clock-offset estimate against exchanges with known offsets and
// delays, the QoS check against DDS's request/offer rules, the launcher link (hello,
// hash, ping) between two launchers of one domain, and the verdict formatting.
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <random>
#include <thread>

#include "sa/catalog/catalog.hpp"
#include "sa/preflight/peer_link.hpp"
#include "sa/preflight/preflight.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa;
using preflight::PingSample;
using preflight::Verdict;

// An exchange with peer clock = local clock + offset and one-way delays d1 (there), d2 (back).
PingSample exchange(int64_t t1, int64_t offset, int64_t d1, int64_t processing, int64_t d2) {
  PingSample s;
  s.t1_ns = t1;
  s.t2_ns = t1 + d1 + offset;
  s.t3_ns = s.t2_ns + processing;
  s.t4_ns = t1 + d1 + processing + d2;
  return s;
}

TEST(ClockEstimate, RecoversOffsetWithinHalfTheBestRoundTrip) {
  const int64_t offset = 2'345'678;  // 2.35 ms: the peer is ahead
  std::mt19937 rng(7);
  std::uniform_int_distribution<int64_t> delay(20'000, 400'000);  // 20-400 us each way, asymmetric
  std::vector<PingSample> s;
  const int64_t t0 = 1'700'000'000'000'000'000;  // realistic CLOCK_REALTIME magnitude
  for (int i = 0; i < 32; ++i) s.push_back(exchange(t0 + i * 10'000'000, offset, delay(rng), 15'000, delay(rng)));
  const auto e = preflight::estimate_clock(s);
  ASSERT_TRUE(e.valid);
  EXPECT_EQ(e.samples, 32);
  EXPECT_LE(std::abs(e.offset_s - 2.345678e-3), e.error_bound_s + 1e-12);
  // The bound is half the best network round trip (processing excluded).
  int64_t best = INT64_MAX;
  for (const auto& x : s) best = std::min(best, (x.t4_ns - x.t1_ns) - (x.t3_ns - x.t2_ns));
  EXPECT_NEAR(e.error_bound_s, 0.5e-9 * static_cast<double>(best), 1e-12);
  EXPECT_NEAR(e.rtt_min_s, 1e-9 * static_cast<double>(best), 1e-12);

  // Symmetric delays: exact.
  const auto sym = preflight::estimate_clock(std::vector<PingSample>{exchange(t0, -500'000, 80'000, 9'000, 80'000)});
  EXPECT_NEAR(sym.offset_s, -0.5e-3, 1e-9);

  EXPECT_EQ(preflight::clock_item("follower", e).verdict, Verdict::warn) << "2.3 ms is above the 1 ms limit";
  EXPECT_EQ(preflight::clock_item("follower", sym).verdict, Verdict::pass);
  EXPECT_EQ(preflight::clock_item("follower", preflight::estimate_clock({})).verdict, Verdict::fail);
}

TEST(Report, FormatsOneLinePerItemWithItsVerdict) {
  preflight::Report r;
  r.add({"peer follower", Verdict::pass, "answered"});
  r.add({"cpu governor", Verdict::warn, "powersave"});
  r.add({"qos", Verdict::fail, "1 pair cannot match"});
  const std::string t = r.format();
  EXPECT_NE(t.find("PASS  peer follower"), std::string::npos) << t;
  EXPECT_NE(t.find("WARN  cpu governor"), std::string::npos);
  EXPECT_NE(t.find("FAIL  qos"), std::string::npos);
  EXPECT_TRUE(r.failed());
  EXPECT_EQ(r.summary(), "1 pass, 1 warn, 1 fail, 0 skip");
  EXPECT_EQ(preflight::check_governor({"performance", "performance"}).verdict, Verdict::pass);
  EXPECT_EQ(preflight::check_governor({"performance", "powersave"}).verdict, Verdict::warn);
  EXPECT_EQ(preflight::check_governor({"", ""}).verdict, Verdict::skip);
}

std::string graph(const std::string& leader_overrides) {
  return "name: g\nexecutor: realtime\nhosts:\n"
         "  - {name: leader, address: 198.18.0.1}\n  - {name: follower, address: 198.18.0.2}\n"
         "processes:\n"
         "  - name: l\n    host: leader\n    components:\n"
         "      - {type: leader_control, params: {task: C}" + leader_overrides + "}\n"
         "  - name: f\n    host: follower\n    components:\n"
         "      - {type: follower_control, params: {task: C}}\n";
}

TEST(QosCheck, PassesTheShippedProfilesAndCatchesAReliableReaderOfABestEffortTopic) {
  catalog::register_all_components();
  const auto ok = preflight::check_qos_graph(runtime::parse_deployment(graph(""), "g.yaml"), "leader");
  EXPECT_EQ(ok.components, 2);
  EXPECT_TRUE(ok.incompatible.empty());
  // leader_control reads follower feedback and follower_control the leader joint state:
  // at least those two pairs cross hosts.
  EXPECT_GE(ok.cross_host_pairs, 2);
  EXPECT_EQ(preflight::qos_item(ok).verdict, Verdict::pass) << preflight::qos_item(ok).detail;

  // DDS request/offer rule: a reliable reader never matches a best-effort writer. The
  // feedback torque is written best effort (control); make the leader read it reliably.
  const auto bad = preflight::check_qos_graph(
      runtime::parse_deployment(graph(", qos_overrides: {sa/follower/feedback_torque: record}"), "g.yaml"), "leader");
  ASSERT_EQ(bad.incompatible.size(), 1u);
  EXPECT_EQ(bad.incompatible[0].topic, "sa/follower/feedback_torque");
  EXPECT_NE(bad.incompatible[0].writer.find("follower_control"), std::string::npos);
  EXPECT_NE(bad.incompatible[0].reader.find("leader_control"), std::string::npos);
  const auto item = preflight::qos_item(bad);
  EXPECT_EQ(item.verdict, Verdict::fail);
  EXPECT_NE(item.detail.find("reliab"), std::string::npos) << item.detail;
}

TEST(QosCheck, AComponentOfTheOtherHostThatCannotBeConfiguredHereOnlyWarns) {
  catalog::register_all_components();
  const std::string text = "name: g\nexecutor: realtime\nhosts:\n"
                           "  - {name: leader, address: 198.18.0.1}\n  - {name: follower, address: 198.18.0.2}\n"
                           "processes:\n"
                           "  - {name: l, host: leader, components: [{type: leader_control, params: {task: C}}]}\n"
                           "  - {name: f, host: follower, components: [{type: follower_control, params: {task: NOPE}}]}\n";
  const auto d = runtime::parse_deployment(text, "g.yaml");
  EXPECT_EQ(preflight::qos_item(preflight::check_qos_graph(d, "leader")).verdict, Verdict::warn);
  EXPECT_EQ(preflight::qos_item(preflight::check_qos_graph(d, "follower")).verdict, Verdict::fail);
}

TEST(PeerLink, TwoLaunchersExchangeHelloHashAndPings) {
  const std::string text = "name: g\nexecutor: realtime\nvars: {x: '1'}\nhosts:\n"
                           "  - {name: leader, address: 198.18.0.1}\n  - {name: follower, address: 198.18.0.2}\n"
                           "processes:\n"
                           "  - {name: l, host: leader, components: [{type: a, params: {x: '${x}'}}]}\n"
                           "  - {name: f, host: follower, components: [{type: b}]}\n";
  const auto d1 = runtime::parse_deployment(text, "dir/one.yaml");
  const auto d2 = runtime::parse_deployment(text, "other/two.yaml", {{"x", "2"}});
  ASSERT_NE(d1.content_hash, d2.content_hash);
  // One domain, loopback only: the two links stand for the two hosts' launchers.
  dds::DomainConfig dc;
  dc.domain_id = test::unique_domain();
  dc.isolated = true;
  dds::Participant p(dc);
  preflight::PeerLink leader(p, d1, "leader");
  // The follower starts later: the leader's repeated hellos must still reach it.
  auto wait_leader = std::async(std::launch::async, [&] { return leader.wait_for_peers(10.0); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  preflight::PeerLink follower(p, d2, "follower");
  const auto seen_by_follower = follower.wait_for_peers(10.0);
  const auto seen_by_leader = wait_leader.get();
  ASSERT_EQ(seen_by_leader.count("follower"), 1u);
  ASSERT_EQ(seen_by_follower.count("leader"), 1u);
  EXPECT_EQ(seen_by_leader.at("follower").hash, d2.content_hash);
  EXPECT_EQ(seen_by_leader.at("follower").file, "two.yaml");
  EXPECT_EQ(seen_by_follower.at("leader").hash, d1.content_hash);
  EXPECT_FALSE(leader.impostor().has_value());

  const auto pings = leader.ping("follower", 16, 0.002, 1.0);
  ASSERT_GE(pings.size(), 14u);
  const auto e = preflight::estimate_clock(pings);
  ASSERT_TRUE(e.valid);
  // Both ends read the same CLOCK_REALTIME: the true offset is 0.
  EXPECT_LE(std::abs(e.offset_s), e.error_bound_s + 1e-6);
  EXPECT_LT(e.rtt_min_s, 0.05);

  follower.say_bye("test over");
  ASSERT_TRUE(test::wait_for(
      [&] {
        static std::vector<preflight::PeerBye> byes;
        for (auto& b : leader.take_byes()) byes.push_back(b);
        return !byes.empty() && byes[0].host == "follower" && byes[0].reason == "test_over";
      },
      5.0));
}

TEST(PeerLink, ASecondLauncherForTheSameHostIsNoticed) {
  const std::string text = "name: g\nexecutor: realtime\nhosts:\n"
                           "  - {name: leader, address: 198.18.0.1}\n  - {name: follower, address: 198.18.0.2}\n"
                           "processes:\n  - {name: l, host: leader, components: [{type: a}]}\n";
  const auto d = runtime::parse_deployment(text, "g.yaml");
  dds::DomainConfig dc;
  dc.domain_id = test::unique_domain();
  dc.isolated = true;
  dds::Participant p(dc);
  preflight::PeerLink first(p, d, "leader");
  preflight::PeerLink second(p, d, "leader");
  second.wait_for_peers(1.0);  // no follower: times out, but hellos went out
  EXPECT_TRUE(test::wait_for([&] { return second.impostor().has_value(); }, 5.0));
}

}  // namespace
