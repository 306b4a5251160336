# Simulated human operators: perception, hand impedance and strategy, skill levels.
sa_add_library(NAME operator_model
  SOURCES src/levels.cpp src/perception.cpp src/operator_model.cpp
  PUBLIC_DEPS sa::common Eigen3::Eigen)
sa_add_library(NAME operator_node
  SOURCES src/operator_node.cpp
  PUBLIC_DEPS sa::operator_model sa::runtime sa::robot_model sa::sim_physics)
set_property(GLOBAL APPEND PROPERTY SA_COMPONENT_LIBRARIES sa::operator_node)
