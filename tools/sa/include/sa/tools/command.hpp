#pragma once
// Subcommand registration for the `sa` tool. Each file in tools/sa/commands/
// defines a setup function and registers it:
//
//   namespace { void setup(CLI::App& app) { auto* c = app.add_subcommand("robot", "..."); ... } }
//   SA_COMMAND(robot, 40, setup);
//
// A subcommand's callback stores its exit status with set_exit_code().
#include <string_view>

#include <CLI/CLI.hpp>

namespace sa::tools {

using CommandSetup = void (*)(CLI::App& app);

struct CommandRegistrar {
  CommandRegistrar(std::string_view name, int order, CommandSetup setup);
};

void set_exit_code(int code);
int exit_code();

// The subcommand `name` of `parent`, created if it does not exist yet (several
// files add to `bench`, `sim`, ...).
CLI::App* ensure_subcommand(CLI::App& parent, const std::string& name, const std::string& description);

// Runs all registered setups on `app`, in ascending order.
void setup_commands(CLI::App& app);

}  // namespace sa::tools

#define SA_COMMAND(name, order, setup) static ::sa::tools::CommandRegistrar sa_command_registrar_##name(#name, order, setup)
