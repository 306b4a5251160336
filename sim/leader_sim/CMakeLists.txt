# The leader side without hardware: the leader arm (joint-space rigid-body dynamics of the
# robot model) under the operator's hand wrench, and a scripted hand.
sa_add_library(NAME leader_sim
  SOURCES src/leader_arm_scene.cpp src/leader_sim_node.cpp src/scripted_hand.cpp src/scripted_hand_node.cpp
  PUBLIC_DEPS sa::runtime sa::sim_physics sa::follower_sim)
set_property(GLOBAL APPEND PROPERTY SA_COMPONENT_LIBRARIES sa::leader_sim)
