#include "sa/dds/topic_registry.hpp"

#include <algorithm>
#include <cctype>
#include <array>
#include <vector>

#include "sa/common/edit_distance.hpp"
#include "sa/common/error.hpp"

namespace sa::dds {

namespace topics {
#define SA_TOPIC(id, name, ctype, qos, doc)                                                          \
  const TopicInfo id##_info{#id, name, "", &ctype##_desc, QosProfile::qos, doc};                     \
  Topic<ctype> id(std::string_view arg) { return Topic<ctype>{&id##_info, expand(id##_info, arg)}; }
#include "sa/dds/topics.def"
#undef SA_TOPIC
}  // namespace topics

namespace {

const std::vector<TopicInfo>& registry() {
  static const std::vector<TopicInfo> all = [] {
    std::vector<TopicInfo> v = {
#define SA_TOPIC(id, name, ctype, qos, doc) topics::id##_info,
#include "sa/dds/topics.def"
#undef SA_TOPIC
    };
    for (auto& t : v) t.type_name = t.descriptor->m_typename;
    return v;
  }();
  return all;
}

}  // namespace

std::span<const TopicInfo> all_topics() { return registry(); }

bool is_control_topic(const TopicInfo& info) {
  static const TopicInfo* const kInputs[] = {&topics::leader_robot_state_info, &topics::follower_robot_state_info,
                                             &topics::follower_feedback_torque_info, &topics::follower_ee_wrench_info,
                                             &topics::contact_state_info};
  for (const TopicInfo* t : kInputs) {
    if (t->id == info.id) return true;
  }
  return is_command_topic(info);
}

bool is_command_topic(const TopicInfo& info) {
  static const TopicInfo* const kCommand[] = {
      &topics::leader_torque_command_info, &topics::follower_torque_command_info, &topics::leader_joint_state_info,
      &topics::leader_hand_wrench_info,    &topics::skill_wrench_info,            &topics::autonomy_level_info,
      &topics::skill_command_info,         &topics::command_info};
  for (const TopicInfo* t : kCommand) {
    if (t->id == info.id) return true;
  }
  return false;
}

std::string expand(const TopicInfo& info, std::string_view arg) {
  const auto pos = info.pattern.find("{}");
  if (pos == std::string_view::npos) return std::string(info.pattern);
  if (arg.empty()) throw sa::ConfigError("topic '" + std::string(info.pattern) + "' needs a camera name");
  for (char c : arg) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) {
      throw sa::ConfigError("camera name '" + std::string(arg) + "' may only contain letters, digits and '_'");
    }
  }
  std::string s(info.pattern);
  s.replace(pos, 2, arg);
  return s;
}

std::optional<std::string> template_argument(const TopicInfo& info, std::string_view name) {
  const auto pos = info.pattern.find("{}");
  if (pos == std::string_view::npos) return std::nullopt;
  const std::string_view prefix = info.pattern.substr(0, pos);
  const std::string_view suffix = info.pattern.substr(pos + 2);
  if (name.size() <= prefix.size() + suffix.size()) return std::nullopt;
  if (name.substr(0, prefix.size()) != prefix) return std::nullopt;
  if (name.substr(name.size() - suffix.size()) != suffix) return std::nullopt;
  std::string arg(name.substr(prefix.size(), name.size() - prefix.size() - suffix.size()));
  if (arg.find('/') != std::string::npos) return std::nullopt;
  return arg;
}

const TopicInfo* find_topic(std::string_view name) {
  for (const auto& t : registry()) {
    if (t.is_template() ? template_argument(t, name).has_value() : t.pattern == name) return &t;
  }
  return nullptr;
}

std::vector<std::string> near_topic_names(std::string_view name, size_t max) {
  std::vector<std::pair<size_t, std::string>> scored;
  for (const auto& t : registry()) scored.emplace_back(edit_distance(name, t.pattern), std::string(t.pattern));
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (size_t i = 0; i < scored.size() && out.size() < max; ++i) out.push_back(scored[i].second);
  return out;
}

}  // namespace sa::dds
