sa_add_test(NAME deployment_test SOURCES deployment_test.cpp DEPS sa::runtime LABELS unit)
sa_add_test(NAME lifecycle_test SOURCES lifecycle_test.cpp DEPS sa::runtime sa::test_support LABELS dds)
sa_add_test(NAME lockstep_determinism_test SOURCES lockstep_determinism_test.cpp DEPS sa::runtime sa::test_support LABELS dds)
sa_add_test(NAME tick_order_test SOURCES tick_order_test.cpp DEPS sa::runtime sa::test_support LABELS dds)
# Label no_sanitizer: ASan reserves terabytes of shadow memory, which mlockall cannot lock
# whatever the privileges, so the set-up's locking and its refusal cannot be seen under it.
sa_add_test(NAME realtime_setup_test SOURCES realtime_setup_test.cpp DEPS sa::runtime sa::test_support LABELS dds no_sanitizer)
