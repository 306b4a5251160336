# The DDS side of `sa topic ...` and `sa graph`: discovery, generic CDR readers, windowed
# statistics and the component graph. Decoding is sa::cdr's; the commands are in tools/inspector.
sa_add_library(NAME inspector
  SOURCES src/discovery.cpp src/subscription.cpp src/stats.cpp src/graph.cpp
  PUBLIC_DEPS sa::dds sa::cdr)
