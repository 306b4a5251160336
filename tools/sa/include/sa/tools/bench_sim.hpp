#pragma once
// `sa bench sim`: the follower simulator's cost per 1 ms tick (free motion and contact-rich
// insertion) and the real-time factor. The lead's `bench` subcommand calls add_bench_sim().
#include <CLI/CLI.hpp>

namespace sa::tools {

// Adds `sim` under the given `bench` (sub)command.
void add_bench_sim(CLI::App& bench);

}  // namespace sa::tools
