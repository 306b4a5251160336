sa_add_library(NAME common
  SOURCES src/edit_distance.cpp src/params.cpp src/yaml.cpp src/logging.cpp src/key_values.cpp src/stats.cpp src/time.cpp src/paths.cpp
  PUBLIC_DEPS Eigen3::Eigen yaml-cpp spdlog::spdlog)
target_compile_definitions(sa_common PRIVATE SA_PROJECT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
