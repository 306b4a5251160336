sa_add_test(NAME robot_model_test SOURCES robot_model_test.cpp DEPS sa::robot_model sa::common LABELS unit TIMEOUT 60)
sa_add_test(NAME panda_description_test SOURCES panda_description_test.cpp DEPS sa::robot_model LABELS unit TIMEOUT 30)
sa_add_test(NAME tool_test SOURCES tool_test.cpp DEPS sa::robot_model sa::common LABELS unit TIMEOUT 30)
# Runs the `sa` binary (SA_BIN); it must be built first.
sa_add_test(NAME robot_cli_test SOURCES robot_cli_test.cpp LABELS unit TIMEOUT 60)
sa_add_test(NAME robot_model_allocation_test SOURCES allocation_test.cpp DEPS sa::robot_model LABELS unit TIMEOUT 30)
