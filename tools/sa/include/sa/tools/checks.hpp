#pragma once
// Range checks for command-line options, applied while CLI11 parses (before any work
// starts); a failed check is a usage error: the message names the option and the range,
// and `sa` exits 2.
//
// CLI11 alone converts "-1" to 2^64-1 for an unsigned option (strtoull), reads "010" as
// octal, and lets "nan" and "inf" through its Range() and PositiveNumber checks.
#include <cstdint>
#include <limits>
#include <string>

#include <CLI/CLI.hpp>

namespace sa::tools {

// A decimal integer in [lo, hi] (no sign for lo >= 0, no leading zeros read as octal).
CLI::Validator int_in(int64_t lo, int64_t hi);
// A decimal unsigned integer in [0, hi]: seeds (hi = INT64_MAX: what a parameter can hold).
CLI::Validator uint_in(uint64_t hi = static_cast<uint64_t>(std::numeric_limits<int64_t>::max()));
// A finite number in [lo, hi]; `lo_open`: strictly above lo (durations, rates).
CLI::Validator number_in(double lo, double hi, bool lo_open = false);
// A finite number > 0: durations, rates, timeouts.
CLI::Validator positive_seconds();
// A task of sim/tasks (its name, e.g. C) or a path to a task .yaml file; the error lists
// the known tasks.
CLI::Validator known_task();
// A comma-separated list of known tasks.
CLI::Validator known_tasks();

// After every command is set up: every unsigned option refuses a sign, every floating
// option refuses nan and inf, so that no option of any command wraps or runs unbounded;
// --domain is 0..232 and --duration / --time-limit are finite and > 0 in every command.
void add_default_checks(CLI::App& app);

}  // namespace sa::tools
