# Hostile and mistaken input at the command line: usage errors exit 2 before any work, a
# deployment that would hang the parser is refused at once, study labels stay valid JSON.
sa_add_test(NAME strict_cli_test SOURCES strict_cli_test.cpp DEPS sa::test_support sa::study LABELS integration
  TIMEOUT 180)
add_dependencies(strict_cli_test sa)
