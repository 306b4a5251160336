#include "sa/catalog/catalog.hpp"

#include "sa/runtime/registry.hpp"

// Each component library exposes `void register_components(ComponentRegistry&)` in
// its node header; list them here.

namespace sa::catalog {

void register_all_components() {
  static bool done = false;
  if (done) return;
  done = true;
  [[maybe_unused]] auto& r = runtime::ComponentRegistry::instance();
}

}  // namespace sa::catalog
