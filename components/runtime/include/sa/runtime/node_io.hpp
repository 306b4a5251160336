#pragma once
// The two endpoints most nodes share, made in configure from the component's context (so
// they are listed in its status like any other endpoint) and used in step():
//   EventWriter        sa/event: kind, "key=value" detail, a value;
//   CommandDispatcher  sa/command: the commands addressed to this component, by verb.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sa/idl/msgs.hpp"
#include "sa/runtime/component.hpp"

namespace sa::runtime {

class EventWriter {
 public:
  EventWriter() = default;
  explicit EventWriter(ComponentContext& ctx);  // makes the sa/event writer

  // Copies into the sample's fixed-size strings (truncating): allocates nothing, never throws.
  void publish(std::string_view kind, std::string_view detail, double value, int64_t stamp_ns) noexcept;

 private:
  dds::Writer<sa_msg_Event> writer_;
};

// poll() takes every pending command, keeps those addressed to this component (target "*",
// its instance name or its type) and calls the handler registered for the verb; other
// targets and verbs are ignored. Handlers run inside step(), so they must not throw.
class CommandDispatcher {
 public:
  using Handler = std::function<void(const sa_msg_Command& command, int64_t now_ns)>;

  CommandDispatcher() = default;
  explicit CommandDispatcher(ComponentContext& ctx);  // makes the sa/command reader

  void on(std::string_view verb, Handler handler);
  void poll(int64_t now_ns) noexcept;

 private:
  bool targets_me(const sa_msg_Command& c) const noexcept;

  std::string name_, type_;
  dds::Reader<sa_msg_Command> reader_;
  std::vector<std::pair<std::string, Handler>> handlers_;
};

}  // namespace sa::runtime
