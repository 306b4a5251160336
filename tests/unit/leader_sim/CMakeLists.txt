sa_add_test(NAME leader_arm_scene_test SOURCES leader_arm_scene_test.cpp DEPS sa::leader_sim LABELS unit)
