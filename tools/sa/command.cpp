#include "sa/tools/command.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace sa::tools {
namespace {

struct Entry {
  std::string name;
  int order;
  CommandSetup setup;
};

std::vector<Entry>& entries() {
  static std::vector<Entry> e;
  return e;
}

int& code() {
  static int c = 0;
  return c;
}

}  // namespace

CommandRegistrar::CommandRegistrar(std::string_view name, int order, CommandSetup setup) {
  entries().push_back(Entry{std::string(name), order, setup});
}

void set_exit_code(int c) { code() = c; }
int exit_code() { return code(); }

CLI::App* ensure_subcommand(CLI::App& parent, const std::string& name, const std::string& description) {
  for (CLI::App* sub : parent.get_subcommands({})) {
    if (sub->get_name() == name) return sub;
  }
  return parent.add_subcommand(name, description);
}

void setup_commands(CLI::App& app) {
  auto sorted = entries();
  std::stable_sort(sorted.begin(), sorted.end(), [](const Entry& a, const Entry& b) { return a.order < b.order; });
  for (const auto& e : sorted) e.setup(app);
}

}  // namespace sa::tools
