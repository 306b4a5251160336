# Trials: the judge of one trial's outcome and stage times, and its component.
sa_add_library(NAME trial
  SOURCES src/trial_judge.cpp
  PUBLIC_DEPS sa::common)
sa_add_library(NAME trial_node
  SOURCES src/trial_monitor_node.cpp
  PUBLIC_DEPS sa::trial sa::runtime sa::robot_model)
set_property(GLOBAL APPEND PROPERTY SA_COMPONENT_LIBRARIES sa::trial_node)
