#pragma once
// Component types by name, for deployment files ("type: follower_control").
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sa/runtime/component.hpp"

namespace sa::runtime {

struct ComponentType {
  std::string name;
  std::string description;
  std::function<std::unique_ptr<Component>()> make;
};

class ComponentRegistry {
 public:
  // The process-wide registry, filled by register_all_components() (sa::catalog).
  static ComponentRegistry& instance();

  void add(ComponentType type);
  const ComponentType* find(std::string_view name) const;
  // Throws ConfigError listing the known types.
  std::unique_ptr<Component> make(std::string_view name) const;
  const std::vector<ComponentType>& types() const { return types_; }

 private:
  std::vector<ComponentType> types_;
};

}  // namespace sa::runtime
