# "A torque-controlled 7-DoF arm" as the controllers see it, and its simulation
# implementation over the simulator's DDS topics.
sa_add_library(NAME robot_interface
  SOURCES src/simulated_arm.cpp
  PUBLIC_DEPS sa::runtime sa::robot_model)
