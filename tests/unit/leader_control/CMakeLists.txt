sa_add_test(NAME leader_controller_test SOURCES leader_controller_test.cpp DEPS sa::leader_control LABELS unit)
sa_add_test(NAME leader_control_node_test SOURCES leader_control_node_test.cpp
  DEPS sa::leader_control_node sa::test_support LABELS dds)
