sa_add_test(NAME params_test SOURCES params_test.cpp DEPS sa::common LABELS unit)
sa_add_test(NAME stats_test SOURCES stats_test.cpp DEPS sa::common LABELS unit)
sa_add_test(NAME edit_distance_test SOURCES edit_distance_test.cpp DEPS sa::common LABELS unit)
