# sa::sim_physics: the follower simulator's physics on ODE (double precision): the arm as
# rigid bodies with hinge joints, the analytic peg/hole contact, sensing (tasks: sa::task).
sa_add_library(NAME sim_physics
  SOURCES
    src/peg_hole_contact.cpp
    src/ode_support.cpp
    src/box_lcp.cpp
    src/peg_dynamics.cpp
    src/grasp.cpp
    src/grasped_peg.cpp
    src/contact_joints.cpp
    src/scene_world.cpp
    src/ground_truth.cpp
    src/free_peg_scene.cpp
    src/probe.cpp
    src/arm_sim.cpp
    src/arm_limits.cpp
    src/follower_scene.cpp
    src/sensing.cpp
  PUBLIC_DEPS sa::common sa::robot_model sa::task Eigen3::Eigen PkgConfig::ODE
  PRIVATE_DEPS spdlog::spdlog)
