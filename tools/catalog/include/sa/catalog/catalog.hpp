#pragma once

namespace sa::catalog {

// Registers every component type of the project with ComponentRegistry::instance().
// Idempotent.
void register_all_components();

}  // namespace sa::catalog
