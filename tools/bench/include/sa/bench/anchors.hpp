#pragma once
// Running anchor programs (ddsperf, cyclictest) and other helpers' output capture.
#include <string>

namespace sa::bench {

// Runs `command` through the shell and returns its standard output ("" if it cannot start).
std::string capture(const std::string& command);

}  // namespace sa::bench
