#pragma once
// One component in a lockstep process, driven through real DDS topics: what the node tests
// share. The test registers the component type, builds a ProcessHost from
// single_component_spec(), makes its endpoints on host.participant() with lockstep_qos()
// and steps the host with run_ticks().
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sa/dds/endpoint.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/runtime/process_host.hpp"

namespace sa::test {

// name: t, executor: lockstep, a unique domain, one process `p` with one component;
// `params` is the body of its YAML flow map ("ramp_s: 0, f_on: 3").
runtime::DeploymentSpec single_component_spec(const std::string& type, const std::string& name,
                                              const std::string& params = "");

// A host for a test: no signal handlers.
runtime::HostOptions test_host_options();

// QoS of a test's endpoints in a lockstep run: no deadline (there is no wall clock).
dds::QosOptions lockstep_qos();

// Everything pending on sa/event as (kind, detail), oldest first.
std::vector<std::pair<std::string, std::string>> take_events(dds::Reader<sa_msg_Event>& events);

// Publishes a command on sa/command.
bool send_command(dds::Writer<sa_msg_Command>& writer, const std::string& target, const std::string& verb,
                  const std::string& args = "", uint64_t request_id = 0);

}  // namespace sa::test
