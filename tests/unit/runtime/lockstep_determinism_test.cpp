// Two lockstep runs with the same inputs produce bit-identical topic streams.
#include <gtest/gtest.h>

#include <cstring>

#include "sa/runtime/process_host.hpp"
#include "sa/test/support.hpp"
#include "sa/test/test_components.hpp"

namespace {

using namespace sa::runtime;

std::vector<std::vector<unsigned char>> record_run(int seed) {
  sa::test::register_test_components();
  const std::string text = "name: t\nexecutor: lockstep\ndomain: " + std::to_string(sa::test::unique_domain()) +
                           "\nprocesses:\n  - name: p\n    components:\n"
                           "      - {type: test_chirp, params: {seed: " +
                           std::to_string(seed) + "}}\n      - {type: test_echo}\n";
  HostOptions o;
  o.install_signal_handlers = false;
  ProcessHost host(parse_deployment(text, "t.yaml"), "", o);
  host.configure();
  sa::dds::QosOptions rec;
  rec.profile = sa::dds::QosProfile::record;
  rec.disable_deadline = true;
  // record QoS is reliable: match the best-effort writers with a best-effort recorder instead.
  rec.profile = sa::dds::QosProfile::control;
  rec.history_depth = 4096;
  sa::dds::Reader<sa_msg_JointState> leader(host.participant(), sa::dds::topics::leader_joint_state(), rec);
  sa::dds::Reader<sa_msg_JointState> follower(host.participant(), sa::dds::topics::follower_joint_state(), rec);
  std::vector<std::vector<unsigned char>> stream;
  auto grab = [&](sa::dds::Reader<sa_msg_JointState>& r) {
    r.take_each([&](const sa_msg_JointState& s, const dds_sample_info_t&) {
      const auto* p = reinterpret_cast<const unsigned char*>(&s);
      stream.emplace_back(p, p + sizeof(s));
    });
  };
  for (int i = 0; i < 20; ++i) {
    host.run_ticks(100);
    grab(leader);
    grab(follower);
  }
  return stream;
}

TEST(LockstepDeterminism, SameSeedSameBytes) {
  const auto a = record_run(11);
  const auto b = record_run(11);
  ASSERT_EQ(a.size(), 4000u) << "every tick of both components delivered";
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "sample " << i;
}

TEST(LockstepDeterminism, DifferentSeedDifferentBytes) {
  const auto a = record_run(11);
  const auto c = record_run(12);
  ASSERT_EQ(a.size(), c.size());
  EXPECT_NE(a, c);
}

}  // namespace
