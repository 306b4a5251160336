# Every component type the `sa` tool can deploy, registered in one place.
get_property(SA_COMPONENT_LIBRARIES GLOBAL PROPERTY SA_COMPONENT_LIBRARIES)
sa_add_library(NAME catalog
  SOURCES src/catalog.cpp
  PUBLIC_DEPS sa::runtime ${SA_COMPONENT_LIBRARIES})
