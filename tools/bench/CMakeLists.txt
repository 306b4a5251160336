# Benchmarks behind `sa bench` (DDS round trip, control loop, simulator, camera path,
# recorder) and `sa camera render`: each prints its figure next to an anchor measured in the
# same run. The one home for benchmarks: components and sim keep what a deployment runs.
sa_add_library(NAME bench
  SOURCES src/rtt.cpp src/loop.cpp src/anchors.cpp src/sim.cpp src/camera.cpp src/record.cpp
  PUBLIC_DEPS sa::runtime sa::sim_physics sa::mcap
  PRIVATE_DEPS sa::security sa::camera_relay_node sa::logger_node sa::task)
