# Inspector tests. The CLI tests run the `sa` tool (SA_BIN) as a subprocess against a
# publisher process; the test-only IDL gives a type that is not in idl/sa_msgs.idl.
sa_add_test(NAME inspector_stats_test SOURCES stats_test.cpp DEPS sa::inspector LABELS unit TIMEOUT 30)
sa_add_test(NAME inspector_graph_test SOURCES graph_test.cpp DEPS sa::inspector LABELS unit TIMEOUT 30)
sa_add_test(NAME inspector_cdr_cyclone_test SOURCES cdr_cyclone_test.cpp DEPS sa::cdr sa::dds sa::test_support
  LABELS dds TIMEOUT 60)

# One consumer only, so idlc_generate's INTERFACE sources compile once.
idlc_generate(TARGET inspector_test_types FILES ${CMAKE_CURRENT_SOURCE_DIR}/inspector_test_types.idl
  DEFAULT_EXTENSIBILITY final)
add_executable(inspector_test_publisher test_publisher.cpp)
target_link_libraries(inspector_test_publisher PRIVATE sa::dds inspector_test_types sa::warnings)

sa_add_test(NAME inspector_cli_test SOURCES inspector_cli_test.cpp DEPS sa::test_support yaml-cpp
  LABELS dds TIMEOUT 120)
target_compile_definitions(inspector_cli_test PRIVATE SA_TEST_PUBLISHER="$<TARGET_FILE:inspector_test_publisher>")
add_dependencies(inspector_cli_test inspector_test_publisher sa)

# Label rates: it asserts a 1 kHz topic's rate, which the sanitizer pass leaves out.
sa_add_test(NAME inspector_sim_test SOURCES inspector_sim_test.cpp DEPS sa::test_support yaml-cpp
  LABELS dds integration rates TIMEOUT 120)
add_dependencies(inspector_sim_test sa)
