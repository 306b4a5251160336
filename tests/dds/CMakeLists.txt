sa_add_test(NAME dds_endpoint_test SOURCES dds_endpoint_test.cpp DEPS sa::dds sa::test_support LABELS dds)
sa_add_test(NAME dds_two_process_test SOURCES dds_two_process_test.cpp DEPS sa::dds sa::test_support LABELS dds)
sa_add_test(NAME topic_registry_test SOURCES topic_registry_test.cpp DEPS sa::dds LABELS unit)
sa_add_subdirectories()
