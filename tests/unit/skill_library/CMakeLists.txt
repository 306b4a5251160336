# Plugins built the way a third party builds one: a MODULE library that links only the
# header-only skill interface (sa::skill_api), named libsa_skill_<name>.so.
add_library(sa_skill_test_square MODULE plugins/test_square_skill.cpp)
target_link_libraries(sa_skill_test_square PRIVATE sa::skill_api sa::warnings)
set_target_properties(sa_skill_test_square PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins)
# Broken ones, for the error paths (a directory of their own).
add_library(sa_skill_bad_abi MODULE plugins/bad_abi_skill.cpp)
add_library(sa_skill_no_entry MODULE plugins/no_entry_skill.cpp)
set_target_properties(sa_skill_bad_abi sa_skill_no_entry PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/broken_plugins)
# Plugins that crash the process that loads them: in registration, in a static constructor.
add_library(sa_skill_crash_register MODULE plugins/crash_register_skill.cpp)
add_library(sa_skill_crash_constructor MODULE plugins/crash_constructor_skill.cpp)
target_link_libraries(sa_skill_crash_register PRIVATE sa::skill_api sa::warnings)
target_link_libraries(sa_skill_crash_constructor PRIVATE sa::skill_api sa::warnings)
set_target_properties(sa_skill_crash_register sa_skill_crash_constructor PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/crashing_plugins)
set(SA_SKILL_TEST_DEFS
  SA_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins"
  SA_TEST_BROKEN_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/broken_plugins"
  SA_TEST_CRASHING_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/crashing_plugins")

sa_add_test(NAME builtin_skills_test SOURCES builtin_skills_test.cpp DEPS sa::skill_library LABELS unit)
# Label no_sanitizer (skill_library_test, skill_cli_test): they check how a plugin that crashes
# (SIGSEGV) is reported; ASan and UBSan catch the fault first and exit the child with status 1.
sa_add_test(NAME skill_library_test SOURCES skill_library_test.cpp DEPS sa::skill_library LABELS unit no_sanitizer)
target_compile_definitions(skill_library_test PRIVATE ${SA_SKILL_TEST_DEFS})
add_dependencies(skill_library_test sa_skill_test_square sa_skill_bad_abi sa_skill_no_entry sa_skill_crash_register
  sa_skill_crash_constructor)

sa_add_test(NAME skill_library_node_test SOURCES skill_library_node_test.cpp
  DEPS sa::skill_library_node sa::autonomy_allocator_node sa::test_support LABELS dds)
target_compile_definitions(skill_library_node_test PRIVATE ${SA_SKILL_TEST_DEFS})
add_dependencies(skill_library_node_test sa_skill_test_square)

# `sa skill list/select/show` as a user runs them (needs the sa tool).
sa_add_test(NAME skill_cli_test SOURCES skill_cli_test.cpp DEPS sa::skill_library_node sa::test_support LABELS dds no_sanitizer
  TIMEOUT 120)
target_compile_definitions(skill_cli_test PRIVATE ${SA_SKILL_TEST_DEFS})
add_dependencies(skill_cli_test sa sa_skill_test_square sa_skill_crash_register sa_skill_crash_constructor)
