# follower_sim component: the ODE follower scene on the runtime.
sa_add_library(NAME follower_sim
  SOURCES src/follower_sim_node.cpp src/start_pose.cpp
  PUBLIC_DEPS sa::runtime sa::sim_physics)
set_property(GLOBAL APPEND PROPERTY SA_COMPONENT_LIBRARIES sa::follower_sim)
