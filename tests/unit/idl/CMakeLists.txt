sa_add_test(NAME sa_msgs_idl_test SOURCES sa_msgs_idl_test.cpp DEPS sa::cdr LABELS unit TIMEOUT 60)
# Runs Fast DDS's Java generator (several seconds); reported as skipped without it.
sa_add_test(NAME idl_fastddsgen_test SOURCES fastddsgen_test.cpp DEPS sa::cdr sa::test_support
  LABELS integration TIMEOUT 300)
set_tests_properties(idl_fastddsgen_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
