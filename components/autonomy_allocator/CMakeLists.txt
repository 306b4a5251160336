sa_add_library(NAME autonomy_allocator
  SOURCES src/autonomy_allocator.cpp
  PUBLIC_DEPS sa::common)
sa_add_library(NAME autonomy_allocator_node
  SOURCES src/autonomy_allocator_node.cpp
  PUBLIC_DEPS sa::autonomy_allocator sa::runtime)
set_property(GLOBAL APPEND PROPERTY SA_COMPONENT_LIBRARIES sa::autonomy_allocator_node)
