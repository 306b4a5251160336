# The `sa topic ...` and `sa graph` commands as functions (CLI code: output, exit codes,
# signal handling) over the inspector's DDS side (components/inspector).
sa_add_library(NAME inspector_cli
  SOURCES src/commands.cpp
  PUBLIC_DEPS sa::inspector sa::cdr)
