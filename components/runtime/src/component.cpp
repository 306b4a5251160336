#include "sa/runtime/component.hpp"

#include <cstdlib>
#include <mutex>

#include "sa/common/key_values.hpp"
#include "sa/common/logging.hpp"
#include "sa/runtime/registry.hpp"

namespace sa::runtime {

std::string_view to_string(ExecutorKind k) { return k == ExecutorKind::lockstep ? "lockstep" : "realtime"; }

std::string_view to_string(TickStage s) {
  switch (s) {
    case TickStage::sensing: return "sensing";
    case TickStage::operator_input: return "operator input";
    case TickStage::state_understanding: return "state understanding";
    case TickStage::allocator: return "allocator";
    case TickStage::skill: return "skill";
    case TickStage::control: return "control";
    case TickStage::observer: return "observer";
  }
  return "?";
}

const std::string& run_token() {
  static const std::string token = [] {
    const char* t = std::getenv("SA_RUN_TOKEN");
    return std::string(t ? t : "");
  }();
  return token;
}

std::string shutdown_args(std::string_view reason) {
  return "reason=" + std::string(reason) + (run_token().empty() ? "" : " token=" + run_token());
}

void StatusReport::counter(std::string_view name, int64_t value) noexcept {
  if (n_ >= kMaxCounters) return;
  const size_t len = std::min(name.size(), sizeof(names_[0]) - 1);
  for (size_t i = 0; i < len; ++i) names_[n_][i] = name[i];
  names_[n_][len] = '\0';
  values_[n_] = value;
  ++n_;
}

void StatusReport::detail(std::string_view text) noexcept { copy_string(detail_, text); }

void StopToken::request(std::string_view reason) noexcept {
  if (requested_.exchange(true, std::memory_order_acq_rel)) return;  // first reason wins
  copy_string(reason_, reason);
}

std::string StopToken::reason() const { return requested() ? std::string(reason_) : std::string(); }

ComponentContext::ComponentContext(ContextInfo info, dds::Participant& participant, const Clock& clock,
                                   StopToken& stop)
    : info_(std::move(info)), participant_(participant), clock_(clock), stop_(stop), logger_(make_logger(info_.name)) {}

dds::QosOptions ComponentContext::qos_for(std::string_view topic_name) const {
  dds::QosOptions o;
  o.disable_deadline = lockstep();
  auto it = info_.qos_overrides.find(topic_name);
  if (it != info_.qos_overrides.end()) o.profile = it->second;
  return o;
}

ComponentRegistry& ComponentRegistry::instance() {
  static ComponentRegistry r;
  return r;
}

void ComponentRegistry::add(ComponentType type) {
  for (auto& t : types_) {
    if (t.name == type.name) {
      t = std::move(type);
      return;
    }
  }
  types_.push_back(std::move(type));
}

const ComponentType* ComponentRegistry::find(std::string_view name) const {
  for (const auto& t : types_) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::unique_ptr<Component> ComponentRegistry::make(std::string_view name) const {
  if (const auto* t = find(name)) return t->make();
  std::string known;
  for (const auto& t : types_) known += (known.empty() ? "" : ", ") + t.name;
  throw ConfigError("unknown component type '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace sa::runtime
