# sa::sim_physics: the follower simulator's physics on ODE (double precision): the arm as
# rigid bodies with hinge joints, the analytic peg/hole contact, tasks as data, sensing.
sa_add_library(NAME sim_physics
  SOURCES
    src/profile.cpp
    src/peg_hole_contact.cpp
    src/ode_support.cpp
    src/box_lcp.cpp
    src/peg_dynamics.cpp
    src/contact_joints.cpp
    src/scene_world.cpp
    src/ground_truth.cpp
    src/free_peg_scene.cpp
    src/probe.cpp
    src/task.cpp
    src/arm_sim.cpp
    src/follower_scene.cpp
    src/sensing.cpp
    src/benchmark.cpp
  PUBLIC_DEPS sa::common sa::robot_model Eigen3::Eigen PkgConfig::ODE
  PRIVATE_DEPS spdlog::spdlog)
# Compiled-in fallback for the task directory (SA_SIM_TASKS_DIR / SA_SOURCE_DIR override it).
target_compile_definitions(sa_sim_physics PRIVATE SA_SIM_TASKS_DEFAULT_DIR="${PROJECT_SOURCE_DIR}/sim/tasks")
