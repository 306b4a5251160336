sa_add_test(NAME autonomy_allocator_test SOURCES autonomy_allocator_test.cpp DEPS sa::autonomy_allocator LABELS unit)
sa_add_test(NAME autonomy_allocator_node_test SOURCES autonomy_allocator_node_test.cpp
  DEPS sa::autonomy_allocator_node sa::test_support LABELS dds)
