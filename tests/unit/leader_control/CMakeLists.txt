sa_add_test(NAME leader_controller_test SOURCES leader_controller_test.cpp DEPS sa::leader_control LABELS unit)
