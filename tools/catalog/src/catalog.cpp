#include "sa/catalog/catalog.hpp"

#include "sa/follower_control/follower_control_node.hpp"
#include "sa/follower_sim/follower_sim_node.hpp"
#include "sa/leader_sim/leader_sim_node.hpp"
#include "sa/leader_control/leader_control_node.hpp"
#include "sa/runtime/registry.hpp"

// Each component library exposes `void register_components(ComponentRegistry&)` in
// its node header; list them here.

namespace sa::catalog {

void register_all_components() {
  static bool done = false;
  if (done) return;
  done = true;
  auto& r = runtime::ComponentRegistry::instance();
  follower_sim::register_components(r);
  leader_sim::register_components(r);
  follower_control::register_components(r);
  leader_control::register_components(r);
}

}  // namespace sa::catalog
