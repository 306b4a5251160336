// Component lifecycle and parameter validation through the real runtime.
#include <gtest/gtest.h>

#include "sa/runtime/process_host.hpp"
#include "sa/test/support.hpp"
#include "sa/test/test_components.hpp"

namespace {

using namespace sa::runtime;

DeploymentSpec spec(const std::string& extra_params = "", const std::string& executor = "lockstep") {
  return parse_deployment("name: t\nexecutor: " + executor + "\ndomain: " + std::to_string(sa::test::unique_domain()) +
                              "\nprocesses:\n  - name: p\n    components:\n"
                              "      - {type: test_chirp, name: chirp, params: {seed: 3" +
                              extra_params + "}}\n      - {type: test_echo, name: echo}\n",
                          "t.yaml");
}

TEST(Lifecycle, ConfigureActivateStepDeactivateShutdownInOrder) {
  sa::test::register_test_components();
  sa::test::lifecycle_log().clear();
  {
    HostOptions o;
    o.install_signal_handlers = false;
    ProcessHost host(spec(), "", o);
    host.configure();
    EXPECT_EQ(host.find("chirp")->state(), sa_msg_STATE_INACTIVE);
    EXPECT_EQ(host.run_ticks(100), 100u);
    EXPECT_EQ(host.find("chirp")->state(), sa_msg_STATE_ACTIVE);
    EXPECT_EQ(host.find("chirp")->ticks(), 100u);
    EXPECT_EQ(host.clock().now_ns(), 100 * sa::kNsPerMs);
  }
  const std::vector<std::string> expected = {"chirp:configure", "echo:configure",  "chirp:activate",
                                             "echo:activate",   "echo:deactivate", "chirp:deactivate",
                                             "echo:shutdown",   "chirp:shutdown"};
  EXPECT_EQ(sa::test::lifecycle_log(), expected);
}

TEST(Lifecycle, UnknownParameterIsRejectedWithItsName) {
  sa::test::register_test_components();
  HostOptions o;
  o.install_signal_handlers = false;
  ProcessHost host(spec(", sead: 4"), "", o);
  try {
    host.configure();
    FAIL() << "expected a ConfigError";
  } catch (const sa::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown parameter 'sead'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t.yaml"), std::string::npos) << e.what();
  }
}

TEST(Lifecycle, OutOfRangeParameterIsRejected) {
  sa::test::register_test_components();
  HostOptions o;
  o.install_signal_handlers = false;
  ProcessHost host(spec(", freq_hz: 1000"), "", o);
  EXPECT_THROW(host.configure(), sa::ConfigError);
}

TEST(Lifecycle, UnknownComponentTypeListsKnownOnes) {
  sa::test::register_test_components();
  HostOptions o;
  o.install_signal_handlers = false;
  ProcessHost host(parse_deployment("name: t\nprocesses:\n  - name: p\n    components: [{type: nosuch}]\n", "t.yaml"),
                   "", o);
  try {
    host.configure();
    FAIL();
  } catch (const sa::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("test_chirp"), std::string::npos) << e.what();
  }
}

TEST(Lifecycle, RealtimeExecutorStepsAndStopsOnRequest) {
  sa::test::register_test_components();
  HostOptions o;
  o.install_signal_handlers = false;
  o.duration_s = 0.3;
  ProcessHost host(spec("", "realtime"), "", o);
  host.configure();
  const int64_t t0 = sa::monotonic_now_ns();
  EXPECT_EQ(host.run(), "duration reached");
  const double elapsed = sa::ns_to_s(sa::monotonic_now_ns() - t0);
  EXPECT_GT(host.find("chirp")->ticks(), 10u);
  EXPECT_LT(elapsed, 2.0);
  // Status samples carry the component's counters.
  EXPECT_GT(host.find("chirp")->period_jitter_us().count(), 0u);
}

TEST(Lifecycle, StatusSamplesArePublished) {
  sa::test::register_test_components();
  HostOptions o;
  o.install_signal_handlers = false;
  ProcessHost host(spec(), "", o);
  host.configure();
  sa::dds::Reader<sa_msg_ComponentStatus> status(host.participant(), sa::dds::topics::status());
  host.run_ticks(1500);  // crosses the 1 s status period once
  std::map<std::string, sa_msg_LifecycleState> seen;
  int64_t published = -1;
  status.take_each([&](const sa_msg_ComponentStatus& s, const dds_sample_info_t&) {
    seen[s.component] = s.state;
    for (uint32_t i = 0; i < s.counters._length; ++i) {
      if (std::string(s.counters._buffer[i].name) == "published") published = s.counters._buffer[i].value;
    }
    EXPECT_NEAR(s.rate_measured_hz, 1000.0, 1.0);
  });
  EXPECT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen["chirp"], sa_msg_STATE_ACTIVE);
  // The status at t = 1 s follows the step of tick 1000: ticks 0..1000 have published.
  EXPECT_EQ(published, 1001);
}

}  // namespace
