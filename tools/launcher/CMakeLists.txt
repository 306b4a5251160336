sa_add_library(NAME launcher
  SOURCES src/launcher.cpp src/launch_preflight.cpp src/status_board.cpp src/status_table.cpp src/supervisor.cpp
  PUBLIC_DEPS sa::runtime sa::catalog
  PRIVATE_DEPS sa::preflight sa::security)
