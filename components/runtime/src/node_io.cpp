#include "sa/runtime/node_io.hpp"

#include <cstring>

#include "sa/common/key_values.hpp"
#include "sa/dds/topic_registry.hpp"

namespace sa::runtime {

EventWriter::EventWriter(ComponentContext& ctx) : writer_(ctx.writer(dds::topics::event())) {}

void EventWriter::publish(std::string_view kind, std::string_view detail, double value, int64_t stamp_ns) noexcept {
  sa_msg_Event e{};
  copy_string(e.kind, kind);
  copy_string(e.detail, detail);
  e.value = value;
  writer_.publish(e, stamp_ns);
}

CommandDispatcher::CommandDispatcher(ComponentContext& ctx)
    : name_(ctx.name()), type_(ctx.type()), reader_(ctx.reader(dds::topics::command())) {}

void CommandDispatcher::on(std::string_view verb, Handler handler) { handlers_.emplace_back(verb, std::move(handler)); }

bool CommandDispatcher::targets_me(const sa_msg_Command& c) const noexcept {
  const std::string_view target(c.target, strnlen(c.target, sizeof(c.target)));
  return target == "*" || target == name_ || target == type_;
}

void CommandDispatcher::poll(int64_t now_ns) noexcept {
  reader_.take_each([&](const sa_msg_Command& c, const dds_sample_info_t&) {
    if (!targets_me(c)) return;
    const std::string_view verb(c.verb, strnlen(c.verb, sizeof(c.verb)));
    for (const auto& [v, handler] : handlers_) {
      if (v == verb) handler(c, now_ns);
    }
  });
}

}  // namespace sa::runtime
