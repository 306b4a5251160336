sa_add_test(NAME cdr_idl_parser_test SOURCES idl_parser_test.cpp DEPS sa::cdr LABELS unit TIMEOUT 60)
sa_add_test(NAME cdr_decode_test SOURCES decode_test.cpp DEPS sa::cdr LABELS unit TIMEOUT 60)
sa_add_test(NAME cdr_value_test SOURCES value_test.cpp DEPS sa::cdr LABELS unit TIMEOUT 60)
sa_add_test(NAME cdr_format_test SOURCES format_test.cpp DEPS sa::cdr LABELS unit TIMEOUT 60)
