// Helpers to run anchor programs (ddsperf, cyclictest) and capture their output.
#include "sa/bench/anchors.hpp"

#include <cstdio>

namespace sa::bench {

std::string capture(const std::string& command) {
  std::string out;
  FILE* p = popen(command.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

}  // namespace sa::bench
