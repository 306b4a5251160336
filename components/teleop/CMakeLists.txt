# Pieces both teleoperation controllers share: modes, the time-domain passivity
# observer/controller, torque limiting, input validation, filters. No DDS.
sa_add_library(NAME teleop
  SOURCES src/tdpa.cpp src/limits.cpp src/mode.cpp src/params.cpp
  PUBLIC_DEPS sa::robot_model sa::common)
