// The leader_control component's configuration as a deployment gives it: the fixture's
// stiffness is rotational only (k_rot); the old six-entry k_c, whose translational entries
// never acted, is refused with the replacement named rather than half-read.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "sa/common/error.hpp"
#include "sa/leader_control/leader_control_node.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/test/node_rig.hpp"

namespace {

using sa::runtime::ProcessHost;

std::unique_ptr<ProcessHost> host(const std::string& params) {
  sa::leader_control::register_components(sa::runtime::ComponentRegistry::instance());
  return std::make_unique<ProcessHost>(sa::test::single_component_spec("leader_control", "leader", params), "",
                                       sa::test::test_host_options());
}

TEST(LeaderControlNode, RotationalFixtureStiffnessConfigures) {
  auto h = host("mode: shared, k_rot: [12, 12, 0]");
  EXPECT_NO_THROW(h->configure());
}

TEST(LeaderControlNode, TheOldKcIsRefusedWithItsReplacementNamed) {
  auto h = host("mode: shared, k_c: [0, 0, 0, 10, 10, 0]");
  try {
    h->configure();
    FAIL() << "k_c was accepted";
  } catch (const sa::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("k_c is replaced by k_rot"), std::string::npos) << what;
  }
}

}  // namespace
