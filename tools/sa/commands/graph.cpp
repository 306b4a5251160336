// sa graph: the live component graph from sa/status and DDS discovery (see docs/inspector.md).
#include <unistd.h>

#include <iostream>
#include <memory>

#include "sa/inspector/commands.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/tools/command.hpp"

namespace {

namespace ins = sa::inspector;

void setup(CLI::App& app) {
  auto o = std::make_shared<ins::GraphOptions>();
  o->domain = sa::runtime::default_domain();
  auto* g = app.add_subcommand("graph", "The live component graph: hosts, processes, state, rates, topics");
  g->add_flag("--watch", o->watch, "Refresh in place until Ctrl-C");
  g->add_flag("--dot", o->dot, "Print Graphviz dot (e.g. sa graph --dot | dot -Tsvg > graph.svg)");
  g->add_option("--interval", o->interval_s, "Seconds between --watch refreshes")->capture_default_str()->check(
      CLI::PositiveNumber);
  g->add_option("--duration", o->duration_s, "With --watch: stop after this many seconds");
  g->add_option("--domain", o->domain, "DDS domain id (default: $SA_DOMAIN, else 42)")->capture_default_str();
  g->add_option("--wait", o->discovery_s, "Longest wait for DDS discovery, s")->capture_default_str()->check(
      CLI::PositiveNumber);
  g->callback([o] {
    o->in_place = isatty(STDOUT_FILENO) != 0;  // redirected output gets one table after another
    ins::install_stop_handlers();
    sa::tools::set_exit_code(ins::graph(*o, std::cout, std::cerr));
  });
}

}  // namespace

SA_COMMAND(graph, 51, setup);
