sa_add_library(NAME runtime
  SOURCES src/component.cpp src/node_io.cpp src/runner.cpp src/executor.cpp src/deployment.cpp src/process_host.cpp
  PUBLIC_DEPS sa::common sa::dds Threads::Threads)
