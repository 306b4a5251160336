sa_add_test(NAME deployment_test SOURCES deployment_test.cpp DEPS sa::runtime LABELS unit)
sa_add_test(NAME lifecycle_test SOURCES lifecycle_test.cpp DEPS sa::runtime sa::test_support LABELS dds)
sa_add_test(NAME lockstep_determinism_test SOURCES lockstep_determinism_test.cpp DEPS sa::runtime sa::test_support LABELS dds)
