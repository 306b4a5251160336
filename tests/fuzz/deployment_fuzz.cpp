// libFuzzer target: the deployment parser (`sa launch FILE`) on arbitrary text, then what the
// launcher derives from a valid file (per-host DDS XML, ports). A bad file throws
// sa::ConfigError naming file:line; none crashes, hangs or exhausts memory.
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "sa/runtime/deployment.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const sa::runtime::DeploymentSpec d =
        sa::runtime::parse_deployment(std::string(sa::fuzz::as_text(data, size)), "fuzz.yaml");
    for (const auto& h : d.hosts) (void)sa::runtime::host_dds_xml(d, h.name);
    for (const auto& p : d.processes) (void)d.processes_on(p.host);
    (void)sa::runtime::dds_ports(d);
  } catch (const sa::ConfigError&) {
  }
  return 0;
}
