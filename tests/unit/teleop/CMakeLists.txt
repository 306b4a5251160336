sa_add_test(NAME tdpa_test SOURCES tdpa_test.cpp DEPS sa::teleop LABELS unit)
sa_add_test(NAME link_fault_test SOURCES link_fault_test.cpp DEPS sa::teleop LABELS unit)
