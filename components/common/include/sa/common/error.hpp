#pragma once
// Errors thrown at configuration and construction time. The 1 kHz paths never
// throw; they return status values and count faults.
#include <stdexcept>
#include <string>

namespace sa {

// A configuration problem, with where it is ("deployment/sim.yaml:14") and what to do.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A runtime failure outside the control loop (I/O, transport set-up, child processes).
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sa
