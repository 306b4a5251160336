sa_add_library(NAME common
  SOURCES src/params.cpp src/logging.cpp src/key_values.cpp src/stats.cpp src/time.cpp
  PUBLIC_DEPS Eigen3::Eigen yaml-cpp spdlog::spdlog)
