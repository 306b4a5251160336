#include "sa/test/node_rig.hpp"

#include "sa/common/key_values.hpp"
#include "sa/test/support.hpp"

namespace sa::test {

runtime::DeploymentSpec single_component_spec(const std::string& type, const std::string& name,
                                              const std::string& params) {
  return runtime::parse_deployment("name: t\nexecutor: lockstep\ndomain: " + std::to_string(unique_domain()) +
                                       "\nprocesses:\n  - name: p\n    components:\n"
                                       "      - {type: " +
                                       type + ", name: " + name + ", params: {" + params + "}}\n",
                                   "t.yaml");
}

runtime::HostOptions test_host_options() {
  runtime::HostOptions o;
  o.install_signal_handlers = false;
  return o;
}

dds::QosOptions lockstep_qos() {
  dds::QosOptions o;
  o.disable_deadline = true;
  return o;
}

std::vector<std::pair<std::string, std::string>> take_events(dds::Reader<sa_msg_Event>& events) {
  std::vector<std::pair<std::string, std::string>> out;
  events.take_each([&](const sa_msg_Event& e, const dds_sample_info_t&) { out.emplace_back(e.kind, e.detail); });
  return out;
}

bool send_command(dds::Writer<sa_msg_Command>& writer, const std::string& target, const std::string& verb,
                  const std::string& args, uint64_t request_id) {
  sa_msg_Command c{};
  copy_string(c.target, target);
  copy_string(c.verb, verb);
  copy_string(c.args, args);
  c.request_id = request_id;
  return writer.publish(c, 0);
}

}  // namespace sa::test
